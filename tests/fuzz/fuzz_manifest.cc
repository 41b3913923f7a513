// The manifest CSV (io/manifest.h).
#include <set>

#include "fbd/io/manifest.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".csv");
  fbd::fuzz::expect_clean([&] {
    const fbd::io::Manifest m = fbd::io::read_manifest(path);
    std::set<std::string> ids;
    for (const auto& e : m.entries) {
      if (!ids.insert(e.clip_id).second) fbd::fuzz::finding("a duplicate clip id was accepted");
      if (!e.distance_m && e.lidar.empty()) fbd::fuzz::finding("a row without distance or lidar");
    }
  });
  return 0;
}
