#include "fbd/dataset/build_config.h"

#include <cmath>

#include "fbd/audio/onset_detector.h"
#include "fbd/core/error.h"
#include "fbd/vision/motion_intersection.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::dataset {

std::pair<int, int> parse_shard(const std::string& shard) {
  if (shard.empty()) return {0, 1};
  const auto slash = shard.find('/');
  try {
    if (slash != std::string::npos) {
      size_t used_i = 0, used_n = 0;
      const int i = std::stoi(shard.substr(0, slash), &used_i);
      const int n = std::stoi(shard.substr(slash + 1), &used_n);
      if (used_i == slash && used_n == shard.size() - slash - 1 && n >= 1 && i >= 0 && i < n)
        return {i, n};
    }
  } catch (const std::logic_error&) {
  }
  throw_input_error(shard, "shard must be i/N with 0 <= i < N, e.g. 0/4", "shard");
}

BuildChoices parse_choices(const BuildConfig& c) {
  BuildChoices b;
  b.flow = vision::parse_flow_backend(c.flow);
  b.event_track = vision::parse_track_source(c.event_track);
  b.event_fit = vision::parse_fit_model(c.event_fit);
  b.onset_highpass = audio::parse_highpass_choice(c.onset_highpass);
  return b;
}

void validate(const BuildConfig& c) {
  auto require = [](bool ok, const std::string& field, const std::string& reason) {
    if (!ok) throw_input_error(field, reason);
  };
  require(!c.manifest.empty(), "--manifest", "a manifest is required");
  require(!c.out.empty(), "--out", "an output folder is required");
  require(c.train_share >= 0 && c.train_share <= 1, "train-share", "must lie in [0, 1]");
  parse_shard(c.shard);
  require(c.window_before_s > 0 && c.window_after_s > 0, "window-before-s",
          "windows must be positive");
  require(c.min_window_gap_s >= 0, "min-window-gap-s", "must be non-negative");
  require(c.full_width >= 32 && c.full_width % 2 == 0, "full-width",
          "must be even and at least 32");
  require(c.crop_size >= 32 && c.crop_size % 8 == 0, "crop-size",
          "must be a multiple of 8, at least 32");
  require(!c.fps_variants.empty(), "fps-variants", "needs at least one frame rate");
  for (int f : c.fps_variants)
    require(f > 0 && f <= 1000, "fps-variants", "frame rates must lie in (0, 1000]");
  require(c.audio_rate_hz >= 8000 && c.audio_rate_hz <= 192000, "audio-rate-hz",
          "must lie in [8000, 192000]");
  require(c.pairs_per_sequence >= 1, "pairs-per-sequence", "must be at least 1");
  require(c.multi_pair_share >= 0 && c.multi_pair_share <= 4, "multi-pair-share",
          "must lie in [0, 4]");
  require(c.impact_clip_s > 0 && c.impact_lead_s >= 0 && c.impact_lead_s < c.impact_clip_s,
          "impact-clip-s", "needs 0 <= impact-lead-s < impact-clip-s");
  require(c.depth_clip_s > 0 && c.depth_lead_s >= 0 && c.depth_lead_s < c.depth_clip_s,
          "depth-clip-s", "needs 0 <= depth-lead-s < depth-clip-s");
  require(c.hfov_deg > 5 && c.hfov_deg < 150, "hfov-deg", "must lie in (5, 150)");
  require(c.max_distance_disagreement_m > 0, "max-distance-disagreement-m", "must be positive");
  // Names are checked here so a typo fails before any clip is read.
  parse_choices(c);
  require(c.event_side_frames >= 0, "event-side-frames", "must be non-negative");
  require(c.event_interpolated_span_s >= 0, "event-interpolated-span-s", "must be non-negative");
  require(c.event_max_offset_s > 0, "event-max-offset-s", "must be positive");
}

}  // namespace fbd::dataset
