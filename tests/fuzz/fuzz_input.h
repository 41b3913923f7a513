#pragma once
// Shared by the harnesses. The readers take paths, so each input is written to
// one temporary file per process. A clean fbd::Error is the right answer to bad
// bytes; any other exception escaping a reader would reach the user as
// "error: internal: ..." with the wrong exit code, so it aborts as a finding,
// like a crash, a sanitizer report, a hang or an absurd allocation.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "fbd/core/error.h"
#include "fbd/core/log.h"

namespace fbd::fuzz {

inline const std::filesystem::path& temp_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(base && *base ? base : "/tmp") /
                              ("fbd-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(temp_dir(), ec);
    });
    log::set_level(log::Level::kQuiet);  // readers' warnings would drown libFuzzer's lines
    return d;
  }();
  return dir;
}

// Writes the input to <temp>/input<extension> and returns that path.
inline std::filesystem::path write_input(const uint8_t* data, size_t size,
                                         const std::string& extension) {
  const std::filesystem::path path = temp_dir() / ("input" + extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz: finding: %s\n", what.c_str());
  std::abort();
}

// Runs `read`; fbd::Error passes, any other exception is a finding.
template <typename F>
void expect_clean(F&& read) {
  try {
    read();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    finding(std::string("a non-fbd exception escaped the reader: ") + e.what());
  }
}

}  // namespace fbd::fuzz
