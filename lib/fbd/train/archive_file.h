#pragma once
// A LibTorch archive (model, checkpoint) written through a temporary name.
// Saved to memory first: LibTorch names the archive inside the zip after the
// file it writes to, and the temporary's name holds the process id, so the
// same weights would give other bytes in every run; a failed write (a full
// disk) also becomes an error naming the file, not a LibTorch trace.
#include <torch/serialize.h>

#include <filesystem>

namespace fbd::train {

void save_archive_atomic(const std::filesystem::path& path,
                         torch::serialize::OutputArchive& archive);

}  // namespace fbd::train
