#pragma once
// Everything fbd-simulate can be told, with the three profiles that fill it in:
// tiny (a dozen small clips for tests), quick (the quickstart's default
// dataset) and paper (the study's scale and mix). Every field is also a
// command-line flag and a config key of the same name (dashes for underscores).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fbd::sim {

struct SimulationConfig {
  std::string profile = "quick";
  std::filesystem::path out;
  uint64_t seed = 1;
  int clips = 240;

  // Camera and video.
  int width = 640;
  int height = 360;
  double fps = 240.0;
  double duration_s = 0.7;   // at least; extended so every arrival fits
  double hfov_deg = 67.0;
  double zoom = 0.0;         // telescope magnification; 0: automatic from distance
  double min_object_px = 24.0;  // automatic zoom keeps objects at least this wide
  double max_zoom = 10.0;
  double readout_ms = 4.0;   // rolling-shutter readout; 0: global shutter
  double exposure_ms = 2.0;
  // What phones record besides a telescope on a tripod at 240 fps. Each is
  // drawn per clip from its own stream, so turning one on leaves the others'
  // draws (and every clip without it) as they were.
  std::vector<double> fps_mix;         // capture rates drawn per clip; empty: every clip at fps
  int min_frames_before_contact = 8;   // low-rate clips are lengthened to hold this many
  bool auto_exposure = false;          // a shutter speed from exposure_ms up to half a frame
  double no_zoom_share = 0.0;          // clips without telescope, whatever the distance
  double no_zoom_min_object_px = 3.0;  // those are drawn near enough for objects this wide
  double global_shutter_share = 0.0;   // clips with readout 0
  double shake_share = 0.0;            // handheld clips
  double shake_px = 3.0;               // their largest shake along each axis
  double clutter_share = 0.0;  // clips with strong floor and wall texture and static clutter
  bool motion_blur = true;
  bool sensor_noise = true;
  bool distractors = true;
  double distractor_share = 0.4;  // clips with moving distractors (when enabled)
  std::string container = "mov";  // mov or mp4
  std::string audio_codec = "aac";  // aac, pcm (mov only) or alac
  double video_bitrate_mbps = 0.0;  // 0: constant quality (crf)
  int crf = 20;
  std::string preset = "veryfast";

  // Scenario mix.
  double distance_min_m = 2.0;
  double distance_max_m = 50.0;
  std::vector<std::string> materials;     // empty: all six
  std::vector<std::string> objects;       // empty: every object of the chosen materials
  std::vector<std::string> motions;       // free_fall, walking, hammer; empty: all
  double human_motion_share = 0.15;       // share of clips with walking or hammer
  std::vector<std::string> environments;  // empty: all five
  double multi_collision_share = 0.15;    // clips with 2–3 colliding objects

  // Sound.
  double temperature_c = 20.0;
  double temperature_spread_c = 5.0;  // per-clip uniform ± spread around temperature_c
  double humidity_pct = 50.0;
  double av_offset_mean_ms = 1.0;     // audio later than video by this on average
  double av_offset_std_ms = 0.3;
  double snr_db_min = 15.0;           // impact versus background noise
  double snr_db_max = 40.0;
  double distractor_sound_share = 0.3;  // clips with off-screen impacts or footsteps
  bool reverb = true;                   // indoor environments only
  bool ground_reflection = true;
  bool air_absorption = true;
  std::filesystem::path sample_folder;  // recorded impacts to mix in (optional)
  double sample_share = 0.5;            // share of impacts taken from the folder

  // LiDAR anchor scan.
  bool lidar = true;
  double lidar_duration_s = 2.0;
  double lidar_range_noise_m = 0.02;
  bool pcd = false;  // also write the merged scan as PCD
  std::vector<double> lidar_offset_m = {0.0, -0.10, 0.05};  // sensor in camera frame (x right, y down, z fwd)

  // Outputs.
  bool manifest_distances = true;  // off: distance_m left empty, the builder uses the scans
  bool masks = true;  // truth/<id>_mask.h5
};

// Every field with its name (the flag and config key, with dashes for
// underscores) and help text, so the command line, config files and the
// record of a run's settings never disagree.
template <typename Visitor>
void visit_simulation_fields(Visitor&& v) {
  v("profile", &SimulationConfig::profile, "Profile filling in every other option: tiny (tests), quick (quickstart) or paper (the study's scale)");
  v("out", &SimulationConfig::out, "Output folder of the dataset");
  v("seed", &SimulationConfig::seed, "Random seed: the same seed gives the same manifest and truth");
  v("clips", &SimulationConfig::clips, "Number of clips");
  v("width", &SimulationConfig::width, "Frame width in pixels");
  v("height", &SimulationConfig::height, "Frame height in pixels");
  v("fps", &SimulationConfig::fps, "Capture frame rate (of every clip unless --fps-mix draws one per clip)");
  v("duration_s", &SimulationConfig::duration_s, "Clip length in seconds (extended so every sound arrival fits)");
  v("hfov_deg", &SimulationConfig::hfov_deg, "Horizontal field of view of the phone camera without telescope");
  v("zoom", &SimulationConfig::zoom, "Telescope magnification; 0 picks one per clip from the distance");
  v("min_object_px", &SimulationConfig::min_object_px, "Automatic zoom keeps objects at least this many pixels wide");
  v("max_zoom", &SimulationConfig::max_zoom, "Largest telescope magnification");
  v("readout_ms", &SimulationConfig::readout_ms, "Rolling-shutter readout, top row to bottom row; 0 for a global shutter");
  v("exposure_ms", &SimulationConfig::exposure_ms, "Exposure time of each row");
  v("fps_mix", &SimulationConfig::fps_mix, "Capture rates drawn per clip, e.g. 240,120,60,30,15 (empty: every clip at --fps)");
  v("min_frames_before_contact", &SimulationConfig::min_frames_before_contact, "Clips at low rates are lengthened so at least this many frames come before and after the first contact");
  v("auto_exposure", &SimulationConfig::auto_exposure, "Exposure per clip like a phone's auto exposure: a shutter speed from --exposure-ms up to half the frame period, longer indoors");
  v("no_zoom_share", &SimulationConfig::no_zoom_share, "Share of clips without telescope (zoom 1) whatever the distance");
  v("no_zoom_min_object_px", &SimulationConfig::no_zoom_min_object_px, "Clips without telescope are drawn near enough for objects at least this many pixels wide");
  v("global_shutter_share", &SimulationConfig::global_shutter_share, "Share of clips with a global shutter (readout 0)");
  v("shake_share", &SimulationConfig::shake_share, "Share of handheld clips: a smooth random shake of the whole image");
  v("shake_px", &SimulationConfig::shake_px, "Largest shift of a handheld clip's shake along each axis, in pixels (each clip draws 50-100 % of it; the roll moves the corners by at most half that)");
  v("clutter_share", &SimulationConfig::clutter_share, "Share of clips with strongly textured floors and walls and static boxes and poles behind the target");
  v("motion_blur", &SimulationConfig::motion_blur, "Average sub-frame samples over the exposure");
  v("sensor_noise", &SimulationConfig::sensor_noise, "Shot and read noise");
  v("distractors", &SimulationConfig::distractors, "Allow moving distractors (people, cars, branches)");
  v("distractor_share", &SimulationConfig::distractor_share, "Share of clips allowed distractors (about half of those get one)");
  v("container", &SimulationConfig::container, "Video container: mov or mp4");
  v("audio_codec", &SimulationConfig::audio_codec, "Audio codec: aac, pcm (mov only) or alac (lossless)");
  v("video_bitrate_mbps", &SimulationConfig::video_bitrate_mbps, "H.264 bitrate; 0 for constant quality (crf)");
  v("crf", &SimulationConfig::crf, "H.264 constant-quality factor when no bitrate is set");
  v("preset", &SimulationConfig::preset, "x264 speed preset");
  v("distance_min_m", &SimulationConfig::distance_min_m, "Nearest collision distance");
  v("distance_max_m", &SimulationConfig::distance_max_m, "Farthest collision distance (up to 65 m)");
  v("materials", &SimulationConfig::materials, "Materials to draw objects from (empty: all six)");
  v("objects", &SimulationConfig::objects, "Objects to draw from (empty: all of the chosen materials)");
  v("motions", &SimulationConfig::motions, "Motions: free_fall, walking, hammer (empty: all)");
  v("human_motion_share", &SimulationConfig::human_motion_share, "Share of clips with walking or hammer strikes");
  v("environments", &SimulationConfig::environments, "Environments (empty: all five)");
  v("multi_collision_share", &SimulationConfig::multi_collision_share, "Share of clips with two or three colliding objects");
  v("temperature_c", &SimulationConfig::temperature_c, "Air temperature of the recording day");
  v("temperature_spread_c", &SimulationConfig::temperature_spread_c, "Per-clip temperature varies uniformly by this much");
  v("humidity_pct", &SimulationConfig::humidity_pct, "Relative humidity (air absorption)");
  v("av_offset_mean_ms", &SimulationConfig::av_offset_mean_ms, "Mean hardware audio-video offset (audio later)");
  v("av_offset_std_ms", &SimulationConfig::av_offset_std_ms, "Standard deviation of the per-clip offset");
  v("snr_db_min", &SimulationConfig::snr_db_min, "Lowest impact-to-background-noise ratio");
  v("snr_db_max", &SimulationConfig::snr_db_max, "Highest impact-to-background-noise ratio");
  v("distractor_sound_share", &SimulationConfig::distractor_sound_share, "Share of clips with an off-screen impact or footstep");
  v("reverb", &SimulationConfig::reverb, "Room reverberation in indoor environments");
  v("ground_reflection", &SimulationConfig::ground_reflection, "Ground-reflected second sound path");
  v("air_absorption", &SimulationConfig::air_absorption, "Frequency-dependent air absorption");
  v("sample_folder", &SimulationConfig::sample_folder, "Folder of recorded impact sounds (WAV/FLAC/OGG) to mix in");
  v("sample_share", &SimulationConfig::sample_share, "Share of impacts taken from the sample folder");
  v("lidar", &SimulationConfig::lidar, "Write a Livox LVX anchor scan per clip");
  v("lidar_duration_s", &SimulationConfig::lidar_duration_s, "Length of each anchor scan");
  v("lidar_range_noise_m", &SimulationConfig::lidar_range_noise_m, "LiDAR range noise (1 sigma)");
  v("pcd", &SimulationConfig::pcd, "Also write each merged scan as PCD");
  v("lidar_offset_m", &SimulationConfig::lidar_offset_m, "LiDAR position in the camera frame (x right, y down, z forward), metres");
  v("manifest_distances", &SimulationConfig::manifest_distances, "Write distance_m into the manifest (off: the builder must use the scans)");
  v("masks", &SimulationConfig::masks, "Write per-frame object masks to truth/<id>_mask.h5");
}

// The settings as a config file that --config reads back.
std::string to_config_text(const SimulationConfig& config);

// The named profile's values. Throws fbd::Error (input) for an unknown name.
SimulationConfig simulation_profile(const std::string& name);
std::vector<std::string> simulation_profile_names();

// Checks every field before any work starts; throws fbd::Error (input) naming
// the field and what is wrong (negative distance, fps <= 0, unknown names, an
// unreadable sample folder, an output folder that cannot be written).
void validate(const SimulationConfig& config);

}  // namespace fbd::sim
