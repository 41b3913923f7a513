#include "fbd/clip/event_choice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fbd::clip {
namespace {

std::string ms(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f ms", 1e3 * s);
  return buf;
}

// Signed offset of `t` from the expected span (negative: before it).
double signed_offset(const ContactPrior& p, double t) {
  return t < p.t_earliest_s ? t - p.t_earliest_s : (t > p.t_latest_s ? t - p.t_latest_s : 0.0);
}

// How many of the other detections an onset follows by the delay `delay_s`
// (within the prior's gate): contacts of one recording share a distance, so
// the right delay explains the sounds of the other contacts too.
int explained_by_delay(const std::vector<vision::VideoEvent>& detections, size_t self,
                       double delay_s, const ContactPrior& p) {
  int n = 0;
  for (size_t k = 0; k < detections.size(); ++k) {
    if (k == self) continue;
    const double expected = detections[k].t_video_s + delay_s;
    for (double o : p.onsets_s)
      if (std::abs(o - expected) <= std::max(p.gate_s, 1e-3)) {
        ++n;
        break;
      }
  }
  return n;
}

}  // namespace

EventChoice choose_event(const std::vector<vision::VideoEvent>& detections,
                         const ContactPrior& prior) {
  EventChoice out;
  const double key = prior.t_key_s();
  std::string rejected;
  std::vector<int> explained(detections.size(), 0);
  if (prior.kind == PriorKind::kMaxDistance)
    for (size_t i = 0; i < detections.size(); ++i)
      explained[i] =
          explained_by_delay(detections, i, prior.t_onset_s - detections[i].t_video_s, prior);
  for (size_t i = 0; i < detections.size(); ++i) {
    const vision::VideoEvent& e = detections[i];
    if (!prior.admits(e.t_video_s)) {
      rejected += (rejected.empty() ? "" : ", ") + ms(signed_offset(prior, e.t_video_s));
      continue;
    }
    ++out.admitted;
    if (out.index < 0) {
      out.index = static_cast<int>(i);
      continue;
    }
    const vision::VideoEvent& best = detections[static_cast<size_t>(out.index)];
    bool better = std::abs(e.t_video_s - key) < std::abs(best.t_video_s - key);
    if (prior.kind == PriorKind::kMaxDistance) {
      const size_t b = static_cast<size_t>(out.index);
      if (explained[i] != explained[b])
        better = explained[i] > explained[b];
      else if (e.quality != best.quality)
        better = static_cast<int>(e.quality) < static_cast<int>(best.quality);
      else
        better = e.t_video_s > best.t_video_s;
    }
    if (better) out.index = static_cast<int>(i);
  }
  if (detections.empty()) {
    out.reason = "no video event";
  } else if (out.index < 0) {
    out.reason = std::to_string(detections.size()) + " video event(s) outside the " +
                 to_string(prior.kind) + " prior (" + rejected +
                 " from the expected contact, gate " + ms(prior.gate_s).substr(1) + ")";
  } else if (out.admitted > 1) {
    out.reason = std::to_string(out.admitted) + " video events inside the prior; kept one";
  }
  return out;
}

}  // namespace fbd::clip
