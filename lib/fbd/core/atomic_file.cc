#include "fbd/core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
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

// The process id in a temporary's name ".tmp-<pid>-<n>-<name>" of the file
// `name`; 0 when the entry is not one.
pid_t temporary_owner(const std::string& entry, const std::string& name) {
  const std::string prefix = ".tmp-";
  if (entry.size() <= prefix.size() + name.size() + 4 ||
      entry.compare(0, prefix.size(), prefix) != 0 ||
      entry.compare(entry.size() - name.size() - 1, name.size() + 1, "-" + name) != 0)
    return 0;
  const std::string middle =
      entry.substr(prefix.size(), entry.size() - prefix.size() - name.size() - 1);
  const size_t dash = middle.find('-');
  if (dash == 0 || dash == std::string::npos || dash + 1 == middle.size() ||
      middle.find_first_not_of("0123456789-") != std::string::npos ||
      middle.find('-', dash + 1) != std::string::npos)
    return 0;
  try {
    return static_cast<pid_t>(std::stol(middle.substr(0, dash)));
  } catch (const std::exception&) {
    return 0;
  }
}

// A killed run leaves its temporaries; the next writer of the same file
// removes those whose process is gone (never a live one's).
void remove_stale_temporaries(const fs::path& final_path) {
  const fs::path folder =
      final_path.parent_path().empty() ? fs::path(".") : final_path.parent_path();
  const std::string name = final_path.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t owner = temporary_owner(it->path().filename().string(), name);
    if (owner <= 0 || owner == getpid()) continue;
    if (kill(owner, 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

// Data reaches the disk before the rename makes it the final file, so a crash
// of the machine cannot leave an empty file under the final name.
void sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}
}  // namespace

AtomicFile::AtomicFile(fs::path final_path) : final_(std::move(final_path)) {
  // The temporary keeps the extension so libraries that pick a format from it still work.
  temp_ = final_.parent_path() / (".tmp-" + std::to_string(getpid()) + "-" +
                                  std::to_string(g_counter++) + "-" + final_.filename().string());
  std::error_code ec;
  if (!final_.parent_path().empty()) fs::create_directories(final_.parent_path(), ec);
  if (ec) throw_input_error(final_.parent_path().string(), "cannot create folder: " + ec.message());
  remove_stale_temporaries(final_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  sync_file(temp_);
  fs::rename(temp_, final_, ec);
  if (ec)
    throw_internal_error(final_.string(), "cannot move finished file into place: " + ec.message());
  committed_ = true;
  sync_file(final_.parent_path().empty() ? fs::path(".") : final_.parent_path());  // the rename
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
