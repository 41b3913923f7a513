// Point clouds (io/point_cloud.h): read_point_cloud picks the reader by content
// and then by extension, so the first byte picks the extension and the rest is
// the file (PCD and PLY through PCL, CSV, LVX).
#include <cmath>

#include "fbd/io/point_cloud.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".pcd", ".ply", ".csv", ".lvx"};
  const auto path = fbd::fuzz::write_input(data + 1, size - 1, kExtensions[data[0] % 4]);
  fbd::fuzz::expect_clean([&] {
    const fbd::io::PointCloud cloud = fbd::io::read_point_cloud(path);
    for (const auto& p : cloud.points)
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m) ||
          fbd::io::is_no_return(p))
        fbd::fuzz::finding("a cloud kept a non-finite or no-return point");
  });
  return 0;
}
