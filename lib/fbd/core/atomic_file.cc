#include "fbd/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "fbd/core/error.h"

namespace fbd {
namespace fs = std::filesystem;

namespace {
std::atomic<int> g_counter{0};

std::string errno_reason() {
  return errno ? std::string(": ") + std::strerror(errno) : std::string();
}
}

AtomicFile::AtomicFile(fs::path final_path) : final_(std::move(final_path)) {
  // The temporary keeps the extension so libraries that pick a format from it still work.
  temp_ = final_.parent_path() / (".tmp-" + std::to_string(getpid()) + "-" +
                                  std::to_string(g_counter++) + "-" + final_.filename().string());
  std::error_code ec;
  if (!final_.parent_path().empty()) fs::create_directories(final_.parent_path(), ec);
  if (ec) throw_input_error(final_.parent_path().string(), "cannot create folder: " + ec.message());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw_internal_error(final_.string(), "cannot move finished file into place: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const fs::path& path, const char* data, size_t size) {
  AtomicFile file(path);
  {
    // The stream leaves errno as the failing call set it: the reason a
    // user can act on (a full disk, a read-only folder).
    errno = 0;
    std::ofstream out(file.temp_path(), std::ios::binary);
    if (!out) throw_input_error(path.string(), "cannot write" + errno_reason());
    out.write(data, static_cast<std::streamsize>(size));
    out.close();
    if (out.fail()) throw_input_error(path.string(), "write failed" + errno_reason());
  }
  file.commit();
}

void write_text_file_atomic(const fs::path& path, const std::string& content) {
  write_file_atomic(path, content.data(), content.size());
}

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path.string(), fs::exists(path) ? "cannot read" : "no such file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace fbd
