#pragma once
// LibTorch's files (fbd-train models and checkpoints, TorchScript networks)
// are ZIP archives whose entries carry CRC-32 checksums that LibTorch does not
// check: a damaged byte of a weight loads as another number, and damaged
// structure reaches LibTorch's parsers. verify_zip_archive checks the
// archive's structure and every entry's checksum before LibTorch reads it.
#include <cstdint>
#include <filesystem>

namespace fbd {

struct ZipSummary {
  uint64_t entries = 0;
  uint64_t data_bytes = 0;  // the entries' uncompressed bytes
};

// Throws fbd::Error (input) naming the file, and the entry where one is at
// fault, when the archive is damaged. Returns false, checking nothing, when
// the file holds no ZIP archive at all (no end record): its own reader then
// says what it is not.
bool verify_zip_archive(const std::filesystem::path& path, ZipSummary* summary = nullptr);

}  // namespace fbd
