#include "fbd/train/archive_file.h"

#include <sstream>

#include "fbd/core/atomic_file.h"

namespace fbd::train {

void save_archive_atomic(const std::filesystem::path& path,
                         torch::serialize::OutputArchive& archive) {
  std::ostringstream bytes;
  archive.save_to(bytes);
  const std::string data = std::move(bytes).str();
  write_file_atomic(path, data.data(), data.size());
}

}  // namespace fbd::train
