#pragma once
// The pictures an encoder predicted a frame from. A B-frame of a stream that
// reorders is predicted from the nearest pictures before and after it that
// are not B-frames; a small, slow body it codes with little residual then
// sits partly where an interpolation of those two pictures puts it. Where
// the body's motion turns between them (a contact) such a frame shows it
// short of where it was, towards where it came from: at H.264 CRF 18–28 by
// a quarter to a third of a pixel, which at 240 fps moves a contact timed on
// it by up to a frame (docs/video-events.md, "Frames the encoder interpolated").
#include <cmath>
#include <limits>
#include <vector>

namespace fbd::vision {

struct ReferenceSpan {
  // Times of the references before and after (−inf / +inf where the decoded
  // range ends first); NaN for a frame predicted from the past alone.
  double from_s = std::numeric_limits<double>::quiet_NaN();
  double to_s = std::numeric_limits<double>::quiet_NaN();

  bool bidirectional() const { return !std::isnan(from_s); }
  // Whether a change of motion anywhere in [t0_s, t1_s] lies between the
  // references, so that this frame is interpolated across it.
  bool covers(double t0_s, double t1_s) const {
    return bidirectional() && from_s <= t0_s && to_s >= t1_s;
  }
};

// Each frame's span from the decoder's flags, for frames in presentation
// order (`t_s` increasing) that are all the frames of the decoded range.
std::vector<ReferenceSpan> reference_spans(const std::vector<double>& t_s,
                                           const std::vector<bool>& bidirectional);

}  // namespace fbd::vision
