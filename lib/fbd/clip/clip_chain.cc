#include "fbd/clip/clip_chain.h"

#include <algorithm>
#include <cstdio>

#include "fbd/core/stopwatch.h"

namespace fbd::clip {
namespace {

std::string seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t);
  return buf;
}

// The source's frame period in real time, from the container's average rate
// (0 when it gives none).
double source_period_s(io::MediaReader& reader) {
  const auto& info = reader.info();
  if (!info.video) return 0;
  const double fps = info.video->nominal_frame_rate.to_double();
  return fps > 0 ? info.time_mapping.video_scale / fps : 0;
}

int rates_found(const std::vector<RateTiming>& rates) {
  return static_cast<int>(std::count_if(rates.begin(), rates.end(),
                                        [](const RateTiming& r) { return r.choice.found(); }));
}

}  // namespace

ContactPrior make_prior(const ClipChainOptions& o, double t_onset_s) {
  return o.distance_m
             ? prior_from_distance(t_onset_s, *o.distance_m, o.speed_of_sound_mps, o.gate_s)
             : prior_from_max_distance(t_onset_s, o.max_distance_m, o.speed_of_sound_mps,
                                       o.slack_s);
}

ClipChainResult run_clip_chain(
    io::MediaReader& reader, const io::AudioTrack& track, const MaskSource& masks,
    vision::OpticalFlow& flow, const ClipChainOptions& o,
    const std::function<void(ContactWindow&&, const ClipChainResult&)>& on_window) {
  ClipChainResult out;
  std::vector<ImpactGroup> groups;
  auto t = Clock::now();
  if (o.given_onsets) {
    out.onsets = *o.given_onsets;
    groups = group_impacts(out.onsets, o.impacts);
  } else {
    Impacts found = find_impacts(track, o.impacts);
    out.onsets = std::move(found.onsets);
    groups = std::move(found.groups);
  }
  out.seconds.impacts = seconds_since(t);
  const std::vector<int> rates = o.fps.empty() ? std::vector<int>{0} : o.fps;
  out.groups = static_cast<int>(groups.size());
  const double side_s = (o.timing.side_frames + 0.5) * source_period_s(reader);
  const double before_s = std::max(o.window_before_s, side_s);
  const double after_s = std::max(o.window_after_s, side_s);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    ImpactGroup& g = groups[gi];
    ContactWindow w;
    w.group_index = static_cast<int>(gi);
    w.prior = make_prior(o, g.t_onset_s());
    if (w.prior.kind == PriorKind::kMaxDistance)
      for (const auto& onset : out.onsets) w.prior.onsets_s.push_back(onset.t_onset_s);
    w.span = window_around(w.prior, before_s, after_s);
    t = Clock::now();
    w.frames = decode_window(reader, w.span.t0_s, w.span.t1_s);
    decode_earlier(reader, o.earlier_span_s, o.earlier_spacing_s, w.frames);
    out.seconds.decode += seconds_since(t);
    if (static_cast<int>(w.frames.size()) < o.min_window_frames) {
      out.warnings.push_back("window at " + seconds(g.t_onset_s()) + " has only " +
                             std::to_string(w.frames.size()) + " frames");
      continue;
    }
    t = Clock::now();
    w.masks = masks.masks(w.frames, w.prior);
    out.seconds.masks += seconds_since(t);
    t = Clock::now();
    WiderWindows wider;  // a low rate's wider window, decoded and segmented once for every body
    auto time_body = [&](size_t body) {
      const vision::MovingRegion region = vision::body_of(w.masks, body);
      std::vector<RateTiming> timed;
      for (int fps : rates)
        timed.push_back(time_contact_at_rate(reader, w.frames, region, fps, w.prior, masks, flow,
                                             o.timing, body, &wider));
      return std::make_pair(region, std::move(timed));
    };
    auto [region, timed] = time_body(0);
    // No contact on the fastest body: the other body that most rates time.
    if (rates_found(timed) == 0)
      for (size_t body = 1; body <= w.masks.other_bodies.size(); ++body) {
        auto [other_region, other_timed] = time_body(body);
        if (rates_found(other_timed) <= rates_found(timed)) continue;
        region = std::move(other_region);
        timed = std::move(other_timed);
        w.body = body;
      }
    w.masks = std::move(region);
    if (w.body > 0)
      out.warnings.push_back("impact at " + seconds(g.t_onset_s()) +
                             ": no contact on the fastest moving body; timed on moving body " +
                             std::to_string(w.body + 1));
    for (RateTiming& r : timed) {
      // Detections the prior refused, or several it admitted: say so.
      if (r.result.found() && !r.choice.reason.empty())
        out.warnings.push_back("impact at " + seconds(g.t_onset_s()) + ", " +
                               std::to_string(r.fps) + " fps: " + r.choice.reason);
      w.rates.push_back(std::move(r));
    }
    out.seconds.timing += seconds_since(t);
    w.impact = std::move(g);
    if (on_window)
      on_window(std::move(w), out);
    else
      out.windows.push_back(std::move(w));
  }
  return out;
}

}  // namespace fbd::clip
