#include "fbd/infer/flash_measure.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/error.h"

namespace fbd::infer {

FlashMeasurement measure_flashes(io::MediaReader& reader, const io::AudioTrack& track,
                                 const FlashMeasureOptions& o) {
  if (!(o.min_distance_m >= 0) || !(o.max_distance_m > o.min_distance_m))
    throw_input_error("--flash-max-distance-m", "must exceed --flash-min-distance-m (at least 0)");
  const double v = o.speed_of_sound_mps;
  const double min_delay_s = o.min_distance_m / v, max_delay_s = o.max_distance_m / v;

  // Only the frames whose bang could be heard in the window.
  vision::FlashDetector detector(o.flash);
  reader.for_each_frame(
      [&](io::VideoFrame& frame) {
        detector.add_frame(frame.bgr, frame.t_s);
        return true;
      },
      o.t0_s - o.av_offset_s - max_delay_s, o.t1_s - o.av_offset_s - min_delay_s);
  const vision::FlashResult flashes = detector.detect();

  FlashMeasurement m;
  m.frames = flashes.frames;
  if (!flashes.found()) {
    m.reason = flashes.reason;
    return m;
  }
  // Flashes in time order, each searching after the bang the one before took.
  double t_free_s = o.t0_s;
  for (size_t i = 0; i < flashes.flashes.size(); ++i) {
    FlashPair p;
    p.index = static_cast<int>(i);
    p.flash = flashes.flashes[i];
    const double t_heard_s = p.flash.t_flash_s + o.av_offset_s;
    const double from_s = std::max(t_heard_s + min_delay_s, t_free_s);
    const double to_s = std::min(t_heard_s + max_delay_s, o.t1_s);
    if (!(to_s > from_s)) {
      p.reason = "no audio left to search for its bang (the window, or an earlier flash's bang)";
      m.pairs.push_back(p);
      continue;
    }
    const audio::BangResult bang = audio::search_bang(track, from_s, to_s, o.bang);
    if (!bang.bang) {
      p.reason = bang.reason;
      m.pairs.push_back(p);
      continue;
    }
    p.bang = bang.bang;
    t_free_s = bang.bang->t_bang_s + o.bang.hold_s;
    p.depth_m = v * (p.bang->t_bang_s - p.flash.t_flash_s - o.av_offset_s);
    p.uncertainty_m = v * std::sqrt(p.flash.uncertainty_s * p.flash.uncertainty_s +
                                    p.bang->uncertainty_s * p.bang->uncertainty_s +
                                    o.av_offset_spread_s * o.av_offset_spread_s);
    // Both ends count: twice the thresholds is good, 1.5 times fair.
    const double flash_margin = p.flash.snr / o.flash.min_step_sigmas;
    const double bang_margin = p.bang->snr_db / o.bang.min_snr_db;
    const double margin = std::min(flash_margin, bang_margin);
    p.quality = margin >= 2 ? "good" : margin >= 1.5 ? "fair" : "poor";
    m.pairs.push_back(p);
  }
  return m;
}

}  // namespace fbd::infer
