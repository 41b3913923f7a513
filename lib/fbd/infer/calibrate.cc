#include "fbd/infer/calibrate.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/core/stats.h"
#include "fbd/io/rig.h"

namespace fbd::infer {
namespace fs = std::filesystem;

Calibration calibrate_offset(const std::vector<std::pair<fs::path, double>>& clips,
                             const MeasureConfig& base, bool temperature_given) {
  if (clips.empty()) throw_input_error("calibrate", "give at least one recording");
  Calibration out;
  for (const auto& [clip, distance_m] : clips) {
    if (!(distance_m > 0))
      throw_input_error("--known-distance-m", "must be a positive distance in metres");
    MeasureConfig c = base;
    c.clip = clip;
    c.method = "physics";
    // One kind of event per calibration: the flash path's arrival pick lags
    // differently from the impact detector's, so auto must not mix them.
    if (c.event == "auto") c.event = "impact";
    c.models.clear();
    c.fps.clear();  // the clip's own rate: the finest timing it has
    c.json.clear();
    c.csv.clear();
    if (!c.rig.empty() && !fs::exists(c.rig)) c.rig.clear();  // calibration creates it
    const Measurement m = measure(c, temperature_given);
    out.speed_of_sound_mps = m.speed_of_sound_mps;
    int used = 0, in_band = 0;
    for (const MeasuredEvent& e : m.events) {
      if (!e.t_audio_s || !e.t_video_s) continue;
      // Heard in one octave band alone, its arrival lags by the band's slow
      // rise as well as by the device: that is no offset to calibrate.
      if (e.audio_in_one_band) {
        ++in_band;
        continue;
      }
      // The delay the distance explains is d/v; the rest is the device's.
      out.offsets_s.push_back(*e.t_audio_s - *e.t_video_s - distance_m / m.speed_of_sound_mps);
      ++used;
    }
    if (in_band > 0)
      out.notes.push_back(clip.string() + ": " + std::to_string(in_band) +
                          " impact(s) heard in one octave band alone left out");
    if (used == 0) out.notes.push_back(clip.string() + ": no impact with a video contact");
  }
  if (out.offsets_s.empty())
    throw_input_error("calibrate", "no impact with a video contact in any of the recordings");
  out.av_offset_s = median(out.offsets_s);
  out.av_offset_spread_s = out.offsets_s.size() > 1 ? robust_sigma(out.offsets_s) : 0.0;
  return out;
}

void write_calibration(const fs::path& rig_path, const Calibration& c) {
  if (rig_path.empty()) throw_input_error("--rig", "calibrate writes the offset into a rig file");
  io::Rig rig = fs::exists(rig_path) ? io::read_rig(rig_path) : io::Rig{};
  rig.has_av_offset = true;
  rig.av_offset_s = c.av_offset_s;
  rig.av_offset_spread_s = c.av_offset_spread_s;
  io::write_rig(rig_path, rig);
}

}  // namespace fbd::infer
