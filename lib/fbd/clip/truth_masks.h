#pragma once
// Stage 3b from a generator's truth: the masks it drew of the body whose
// sound a window is built around (truth/<id>_mask.h5, docs/formats.md). For
// measuring the rest of the chain behind perfect masks only: a recording
// without truth has none, and nothing on the path of a new recording uses it.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/clip/mask_source.h"
#include "fbd/io/truth.h"

namespace fbd::clip {

class TruthMasks : public MaskSource {
 public:
  // `mask_file` holds /t_s (frame times) and /mask (frames × H × W, each
  // body's pixels labelled its index + 1); `events` are the truth's, which
  // tell the body whose sound is nearest a window's onset. Throws fbd::Error
  // (input) naming the file when it cannot be read.
  TruthMasks(std::filesystem::path mask_file, std::vector<io::TruthEvent> events);
  // Frames with no truth frame at their time (within 0.1 ms) get no mask.
  vision::MovingRegion masks(const FrameWindow& window, const ContactPrior& prior) const override;
  std::string name() const override { return "truth"; }

  // The body whose audible sound arrives nearest `t_onset_s` (0 without one
  // within 30 ms: the main object).
  int body_heard_at(double t_onset_s) const;

 private:
  std::filesystem::path file_;
  std::vector<io::TruthEvent> events_;
  std::vector<double> t_s_;
  int height_ = 0, width_ = 0;
};

}  // namespace fbd::clip
