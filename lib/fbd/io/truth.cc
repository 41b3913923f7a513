#include "fbd/io/truth.h"

#include <nlohmann/json.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"

namespace fbd::io {
using nlohmann::json;

namespace {
json optional_number(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}
std::optional<double> number_or_null(const json& j) {
  return j.is_null() ? std::nullopt : std::optional<double>(j.get<double>());
}
}  // namespace

void write_truth(const std::filesystem::path& path, const ClipTruth& t) {
  json j;
  j["schema_version"] = t.schema_version;
  const auto& e = t.entry;
  j["manifest"] = {{"clip_id", e.clip_id},
                   {"video", e.video.generic_string()},
                   {"lidar", e.lidar.generic_string()},
                   {"distance_m", optional_number(e.distance_m)},
                   {"object", e.object},
                   {"material", e.material},
                   {"motion", e.motion},
                   {"environment", e.environment},
                   {"split", e.split}};
  // The anchor hint, where the writer gave one: a resumed simulation rebuilds
  // its manifest rows from these files.
  if (e.anchor_azimuth_deg && e.anchor_elevation_deg) {
    j["manifest"]["anchor_azimuth_deg"] = *e.anchor_azimuth_deg;
    j["manifest"]["anchor_elevation_deg"] = *e.anchor_elevation_deg;
  }
  j["camera"] = {{"fps", t.fps},
                 {"width", t.width},
                 {"height", t.height},
                 {"zoom", t.zoom},
                 {"pitch_deg", t.pitch_deg},
                 {"readout_s", t.readout_s},
                 {"exposure_s", t.exposure_s}};
  // Written only when set, so the files of still, plain clips keep their bytes.
  if (t.shake_px > 0) j["camera"]["shake_px"] = t.shake_px;
  if (t.clutter) j["scene"] = {{"clutter", true}};
  j["sound"] = {{"temperature_c", t.temperature_c},
                {"speed_of_sound_mps", t.speed_of_sound_mps},
                {"av_offset_s", t.av_offset_s},
                {"snr_db", t.snr_db}};
  j["distance_m"] = t.distance_m;
  j["anchor"] = {{"range_m", t.anchor_range_m}, {"center_m", t.anchor_center_m}};
  json events = json::array();
  for (const auto& ev : t.events)
    events.push_back({{"body", ev.body},
                      {"kind", ev.kind},
                      {"t_contact_s", ev.t_contact_s},
                      {"t_audio_arrival_s", ev.t_audio_arrival_s},
                      {"distance_m", ev.distance_m},
                      {"impact_speed_mps", ev.impact_speed_mps},
                      {"position_m", ev.position_m},
                      {"audible", ev.audible},
                      {"sound", ev.sound}});
  j["events"] = events;
  json distractors = json::array();
  for (const auto& d : t.distractor_sounds)
    distractors.push_back({{"kind", d.kind},
                           {"t_audio_arrival_s", d.t_audio_arrival_s},
                           {"distance_m", d.distance_m}});
  j["distractor_sounds"] = distractors;
  json frames = json::array();
  for (const auto& f : t.frames)
    frames.push_back({{"t_s", f.t_s}, {"bbox", f.bbox}, {"visible", f.visible}});
  j["track"] = frames;
  j["mask_file"] = t.mask_file;
  write_text_file_atomic(path, j.dump(1) + "\n");
}

ClipTruth read_truth(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  try {
    const json j = json::parse(text);
    ClipTruth t;
    t.schema_version = j.at("schema_version").get<int>();
    const json& m = j.at("manifest");
    t.entry.clip_id = m.at("clip_id").get<std::string>();
    t.entry.video = m.at("video").get<std::string>();
    t.entry.lidar = m.at("lidar").get<std::string>();
    t.entry.distance_m = number_or_null(m.at("distance_m"));
    t.entry.object = m.at("object").get<std::string>();
    t.entry.material = m.at("material").get<std::string>();
    t.entry.motion = m.at("motion").get<std::string>();
    t.entry.environment = m.at("environment").get<std::string>();
    t.entry.split = m.at("split").get<std::string>();
    if (m.contains("anchor_azimuth_deg") && m.contains("anchor_elevation_deg")) {
      t.entry.anchor_azimuth_deg = m.at("anchor_azimuth_deg").get<double>();
      t.entry.anchor_elevation_deg = m.at("anchor_elevation_deg").get<double>();
    }
    const json& c = j.at("camera");
    t.fps = c.at("fps");
    t.width = c.at("width");
    t.height = c.at("height");
    t.zoom = c.at("zoom");
    t.pitch_deg = c.at("pitch_deg");
    t.readout_s = c.at("readout_s");
    t.exposure_s = c.at("exposure_s");
    t.shake_px = c.value("shake_px", 0.0);
    if (j.contains("scene")) t.clutter = j.at("scene").value("clutter", false);
    const json& s = j.at("sound");
    t.temperature_c = s.at("temperature_c");
    t.speed_of_sound_mps = s.at("speed_of_sound_mps");
    t.av_offset_s = s.at("av_offset_s");
    t.snr_db = s.at("snr_db");
    t.distance_m = j.at("distance_m");
    t.anchor_range_m = j.at("anchor").at("range_m");
    t.anchor_center_m = j.at("anchor").at("center_m").get<std::array<double, 3>>();
    for (const json& ev : j.at("events")) {
      TruthEvent e;
      e.body = ev.at("body");
      e.kind = ev.at("kind").get<std::string>();
      e.t_contact_s = ev.at("t_contact_s");
      e.t_audio_arrival_s = ev.at("t_audio_arrival_s");
      e.distance_m = ev.at("distance_m");
      e.impact_speed_mps = ev.at("impact_speed_mps");
      e.position_m = ev.at("position_m").get<std::array<double, 3>>();
      e.audible = ev.at("audible");
      e.sound = ev.at("sound").get<std::string>();
      t.events.push_back(e);
    }
    for (const json& d : j.at("distractor_sounds"))
      t.distractor_sounds.push_back(
          {d.at("kind").get<std::string>(), d.at("t_audio_arrival_s"), d.at("distance_m")});
    for (const json& f : j.at("track"))
      t.frames.push_back({f.at("t_s"), f.at("bbox").get<std::array<int, 4>>(), f.at("visible")});
    t.mask_file = j.at("mask_file").get<std::string>();
    return t;
  } catch (const json::exception& e) {
    throw_input_error(path.string(), std::string("malformed truth file: ") + e.what());
  }
}

}  // namespace fbd::io
