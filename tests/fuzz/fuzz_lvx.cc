// Livox recordings (io/lvx.h): LVX v1.0/v1.1 and LVX2 share one entry point
// that dispatches on the header's version.
#include "fbd/io/lvx.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".lvx");
  fbd::fuzz::expect_clean([&] {
    const fbd::io::LidarRecording rec = fbd::io::read_lvx(path);
    const fbd::io::PointCloud cloud = fbd::io::merge_frames(rec);
    if (cloud.points.size() + cloud.dropped_count() != rec.point_count())
      fbd::fuzz::finding("merged points do not add up to the recording's");
  });
  return 0;
}
