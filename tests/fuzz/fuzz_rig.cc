// rig.toml (io/rig.h).
#include <cmath>

#include "fbd/io/rig.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".toml");
  fbd::fuzz::expect_clean([&] {
    const fbd::io::Rig rig = fbd::io::read_rig(path);
    for (const auto& c : rig.cameras)
      if (c.width <= 0 || c.height <= 0 || !std::isfinite(c.fx_px) || !(c.fx_px > 0))
        fbd::fuzz::finding("a camera with a bad size or focal length was accepted");
    if (!rig.default_camera.empty()) rig.camera_for("");
  });
  return 0;
}
