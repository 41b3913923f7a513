// Hand labels and hand-drawn boxes (dataset/label_overrides.h): two CSV
// readers over one table parser; the first byte picks which one reads.
#include <cmath>

#include "fbd/dataset/label_overrides.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto path = fbd::fuzz::write_input(data + 1, size - 1, ".csv");
  fbd::fuzz::expect_clean([&] {
    if (data[0] & 1) {
      for (const auto& [clip, boxes] : fbd::dataset::read_box_overrides(path))
        for (const auto& b : boxes)
          if (!std::isfinite(b.t_video_s) || b.width <= 0 || b.height <= 0)
            fbd::fuzz::finding("a box with a bad time or size was accepted");
    } else {
      for (const auto& [clip, labels] : fbd::dataset::read_label_overrides(path))
        for (const auto& l : labels)
          if (!std::isfinite(l.t_onset_s)) fbd::fuzz::finding("a label that is not finite");
    }
  });
  return 0;
}
