#include "fbd/clip/contact_timing.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/time_base.h"
#include "fbd/vision/decimation.h"

namespace fbd::clip {
namespace {

// The frames the event search sees, each with its mask.
struct SearchFrames {
  std::vector<vision::ObjectFrame> frames;
  std::vector<int> to_kept;
};

SearchFrames frames_of(const FrameWindow& w, const vision::MovingRegion& region,
                       const std::vector<size_t>& indices) {
  SearchFrames out;
  for (size_t i : indices) {
    vision::ObjectFrame f;
    f.bgr = w.bgr[i];
    f.t_s = w.t_s[i];
    f.mask = region.masks[i];
    if (i < region.boxes.size()) f.mask_bound = region.boxes[i];
    if (i < region.camera_to_key.size()) f.to_reference = region.camera_to_key[i];
    if (i < w.references.size()) f.references = w.references[i];
    out.frames.push_back(f);
  }
  return out;
}

// The body of `region` nearest `box` (by the centres of the union boxes);
// body 0 stays the fastest.
size_t same_body(const vision::MovingRegion& region, size_t body, const cv::Rect& box) {
  if (body == 0) return 0;
  auto centre = [](const cv::Rect& r) {
    return cv::Point2d(r.x + 0.5 * r.width, r.y + 0.5 * r.height);
  };
  size_t nearest = 0;
  double best = cv::norm(centre(region.union_box) - centre(box));
  for (size_t j = 0; j < region.other_bodies.size(); ++j) {
    const double d = cv::norm(centre(region.other_bodies[j].union_box) - centre(box));
    if (d < best) best = d, nearest = j + 1;
  }
  return nearest;
}

// A wider window [t0_s, t1_s] decoded again, thinned to `fps` in step with
// the rate's frames (`period_s` apart, so the frames both hold are the same
// frames), and segmented on its own.
SearchFrames widened_frames(io::MediaReader& reader, const FrameWindow& window, double t0_s,
                            double t1_s, double fps, double period_s,
                            const std::vector<double>& kept_t, const ContactPrior& prior,
                            const MaskSource& mask_source, size_t body, const cv::Rect& body_box,
                            WiderWindows* wider) {
  const int key = static_cast<int>(std::lround(fps));
  WiderWindows local;
  if (!wider) wider = &local;
  auto found = wider->by_fps.find(key);
  if (found == wider->by_fps.end()) {
    FrameWindow all = decode_window(reader, t0_s, t1_s);
    if (all.empty()) return {};
    for (size_t i = 0; i < window.earlier_t_s.size(); ++i) {
      if (window.earlier_t_s[i] >= all.t_s.front()) break;
      all.earlier_t_s.push_back(window.earlier_t_s[i]);
      all.earlier_bgr.push_back(window.earlier_bgr[i]);
    }
    all.earlier_spacing_s = window.earlier_spacing_s;
    WiderWindows::Entry e;
    e.frames = all.select(thin_on_grid(all, fps, period_s, kept_t.front()));
    e.region = mask_source.masks(e.frames, prior);
    found = wider->by_fps.emplace(key, std::move(e)).first;
  }
  const FrameWindow& wide = found->second.frames;
  const vision::MovingRegion& segmented = found->second.region;
  const vision::MovingRegion region =
      vision::body_of(segmented, same_body(segmented, body, body_box));
  std::vector<size_t> every(wide.size());
  for (size_t k = 0; k < every.size(); ++k) every[k] = k;
  SearchFrames out = frames_of(wide, region, every);
  for (const auto& f : out.frames) {
    int at = -1;
    for (size_t j = 0; j < kept_t.size(); ++j)
      if (std::abs(kept_t[j] - f.t_s) < 1e-6) at = static_cast<int>(j);
    out.to_kept.push_back(at);
  }
  return out;
}

}  // namespace

int RateTiming::kept_frame_before() const {
  const auto* e = event();
  return e ? searched_to_kept[static_cast<size_t>(e->frame_before)] : -1;
}

int RateTiming::kept_frame_after() const {
  const auto* e = event();
  return e ? searched_to_kept[static_cast<size_t>(e->frame_after)] : -1;
}

RateTiming time_contact_at_rate(io::MediaReader& reader, const FrameWindow& window,
                                const vision::MovingRegion& masks, int fps,
                                const ContactPrior& prior, const MaskSource& mask_source,
                                vision::OpticalFlow& flow, const ContactTimingOptions& options,
                                size_t body, WiderWindows* wider) {
  RateTiming out;
  const std::vector<size_t> idx = vision::decimate_frames(window.t_s, fps > 0 ? fps : 1e9);
  out.fps = fps > 0 || window.size() < 2
                ? fps
                : static_cast<int>(std::lround(1.0 / FrameTimeline(window.t_s).median_period_s()));
  for (size_t i : idx) out.kept.push_back(static_cast<int>(i));
  SearchFrames sf = frames_of(window, masks, idx);
  for (size_t k = 0; k < sf.frames.size(); ++k) sf.to_kept.push_back(static_cast<int>(k));

  // Too few of the rate's frames on a side of the span: widen by its own
  // frame period (the source's, when that is slower).
  const auto& fr = sf.frames;
  const int n_before =
      static_cast<int>(std::count_if(fr.begin(), fr.end(), [&](const vision::ObjectFrame& f) {
        return f.t_s < prior.t_earliest_s;
      }));
  const int n_after =
      static_cast<int>(std::count_if(fr.begin(), fr.end(), [&](const vision::ObjectFrame& f) {
        return f.t_s >= prior.t_latest_s;
      }));
  if (fr.size() >= 2 && std::min(n_before, n_after) < options.side_frames) {
    const double period = (fr.back().t_s - fr.front().t_s) / static_cast<double>(fr.size() - 1);
    const double side_s = (options.side_frames + 0.5) * period;
    std::vector<double> kept_t;
    for (const auto& f : fr) kept_t.push_back(f.t_s);
    sf = widened_frames(reader, window, prior.t_earliest_s - side_s, prior.t_latest_s + side_s, fps,
                        period, kept_t, prior, mask_source, body, masks.union_box, wider);
    out.widened = true;
  }
  out.searched_to_kept = sf.to_kept;
  vision::VideoEventOptions events = options.events;
  if (prior.kind == PriorKind::kKnownDistance)
    events.coarse.rest_noise_below = options.known_distance_rest_noise_below;
  out.result = vision::detect_video_events(sf.frames, flow, events);
  out.choice = choose_event(out.result.events, prior);
  if (!out.result.found()) out.choice.reason = out.result.reason;
  return out;
}

}  // namespace fbd::clip
