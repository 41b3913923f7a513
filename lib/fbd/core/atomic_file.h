#pragma once
// Writing a file under its final name only once it is complete: write to a
// temporary sibling, then rename. An interrupted run leaves the old file (or
// nothing) under the final name, never a half-written one.
#include <filesystem>
#include <string>

namespace fbd {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  ~AtomicFile();  // removes the temporary when commit() was not reached
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Write `content` (or `size` bytes at `data`) to `path` through an
// AtomicFile; a failure names the file and the system's reason.
void write_file_atomic(const std::filesystem::path& path, const char* data, size_t size);
void write_text_file_atomic(const std::filesystem::path& path, const std::string& content);
std::string read_text_file(const std::filesystem::path& path);

}  // namespace fbd
