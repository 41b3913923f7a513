#include "fbd/dataset/chain_settings.h"

#include <sstream>
#include <toml.hpp>
#include <type_traits>

#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/core/utf8.h"

namespace fbd::dataset {

clip::ClipChainOptions chain_options(const BuildConfig& c, const BuildChoices& choices,
                                     const io::CameraIntrinsics& camera,
                                     std::optional<double> distance_m, double speed_mps) {
  clip::ClipChainOptions co;
  co.impacts.group_gap_s = c.min_window_gap_s;
  co.impacts.onset.highpass = choices.onset_highpass;
  co.impacts.onset.band_onsets = c.onset_bands;
  co.distance_m = distance_m;
  co.gate_s = c.event_max_offset_s;
  co.speed_of_sound_mps = speed_mps;
  co.window_before_s = c.window_before_s;
  co.window_after_s = c.window_after_s;
  co.fps = c.fps_variants;
  co.timing.side_frames = c.event_side_frames;
  co.timing.events.flow.backend = choices.flow;
  co.timing.events.fine.readout_s = camera.rolling_shutter_readout_s;
  co.timing.events.fine.exposure_s = camera.exposure_s;
  co.timing.events.fine.track = choices.event_track;
  co.timing.events.fine.fit = choices.event_fit;
  co.timing.events.max_interpolated_span_s = c.event_interpolated_span_s;
  return co;
}

BuildConfig read_build_config(const std::string& config_text, const std::string& subject) {
  require_utf8(config_text, subject, "TOML");  // before toml11, which misreads bad bytes
  toml::value root;
  try {
    std::istringstream in(config_text);
    root = toml::parse(in, subject);
  } catch (const std::exception& e) {
    throw_input_error(subject, std::string("its build settings do not parse: ") + e.what());
  }
  BuildConfig c;
  visit_build_fields([&](const char* field, auto member, const char*) {
    const std::string key = ConfigText::flag_name(field);
    if (!root.contains(key)) return;
    using T = std::decay_t<decltype(c.*member)>;
    try {
      if constexpr (std::is_same_v<T, std::filesystem::path>)
        c.*member = toml::find<std::string>(root, key);
      else if constexpr (std::is_same_v<T, double>)
        c.*member = toml::find<double>(root, key);  // toml11 widens integers
      else
        c.*member = toml::find<T>(root, key);
    } catch (const std::exception& e) {
      throw_input_error(subject, "build setting '" + key + "': " + e.what());
    }
  });
  return c;
}

}  // namespace fbd::dataset
