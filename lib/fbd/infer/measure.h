#pragma once
// fbd-measure: the distance of every impact in one recording nobody
// labelled. The physics method needs no trained model (the delay from the
// video contact to the sound's onset, less the device's offset from the
// rig); the learned one runs MAVNet and the depth regressor of a runs
// folder through the same pipeline as fbd-eval. Nothing uses a distance.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fbd/infer/object_trace.h"
#include "fbd/infer/scene_depth.h"

namespace fbd::infer {

struct MeasureConfig {
  std::filesystem::path clip;
  std::filesystem::path models;  // a runs folder (fbd-train outputs); empty: physics only
  std::string method = "auto";   // auto (both when --models is given), physics, learned
  std::filesystem::path rig;     // optional: the device's offset, temperature, cameras
  double temperature_c = 20;     // air temperature; the rig's when only it gives one
  std::string window;            // "START:END" seconds: impacts heard in it only
  std::filesystem::path json, csv;
  std::vector<int> fps;  // rates to time the contact at (empty: the source's)
  double max_distance_m = 80;
  // Decoded before the prior's earliest contact and after its latest (the
  // prior spans max_distance_m / v already; the builder's windows, around a
  // known delay, need wider margins).
  double window_margin_s = 0.05;
  // Every impact is its own event: onsets closer than impact_gap_s are one
  // sound (the builder groups a collision's bounces into one window instead).
  double impact_gap_s = 0.03;
  int max_impacts = 20;          // the loudest kept
  double impact_within_db = 20;  // onsets this much quieter than the loudest are other sounds
  double pair_threshold = 0.5;
  std::string event = "auto";  // auto (impacts, else flashes), impact, flash
  double flash_min_distance_m = 20, flash_max_distance_m = 10000;
  // For a person to look at (overlay_video.h, timeline_plot.h).
  std::filesystem::path overlay, plot;
  // The scene's metric depth map (scene_depth.h): a monocular network
  // anchored on the impacts' depths.
  std::filesystem::path scene_depth;
  std::filesystem::path scene_model;     // empty: the monodepth run in `models`
  std::string scene_anchor = "physics";  // whose depths anchor it: physics or learned
  std::string scene_region = "object";   // object or below
  int scene_frame_width = 0;  // 0: 256 (fbd-build-dataset's frames) for an fbd-train model,
                              // the source's width for TorchScript
  std::string scene_output = "metric";  // TorchScript: metric, relative or inverse
  int scene_input_width = 0, scene_input_height = 0;
  int scene_multiple_of = 14;
  std::vector<double> scene_mean = {0.485, 0.456, 0.406};
  std::vector<double> scene_std = {0.229, 0.224, 0.225};
};

template <typename Visitor>
void visit_measure_fields(Visitor&& v) {
  v("models", &MeasureConfig::models,
    "Folder of trained runs (mavnet/, depth/) for the learned method; without it only physics");
  v("method", &MeasureConfig::method,
    "auto (learned and physics side by side when --models is given), physics or learned");
  v("rig", &MeasureConfig::rig,
    "rig.toml: the device's audio-video offset (av_offset_s), temperature, cameras");
  v("temperature_c", &MeasureConfig::temperature_c,
    "Air temperature for the speed of sound (default 20; the rig's when only it gives one)");
  v("window", &MeasureConfig::window, "START:END (seconds): only impacts heard in this window");
  v("json", &MeasureConfig::json, "Write the events as JSON here");
  v("csv", &MeasureConfig::csv, "Write the events as CSV here");
  v("fps", &MeasureConfig::fps, "Frame rates to time the contact at (default: the clip's own)");
  v("max_distance_m", &MeasureConfig::max_distance_m,
    "Largest plausible distance: bounds how long before its sound a contact can lie");
  v("window_margin_s", &MeasureConfig::window_margin_s,
    "Video decoded before the earliest and after the latest plausible contact of each impact");
  v("impact_gap_s", &MeasureConfig::impact_gap_s,
    "Onsets closer than this are one impact; farther apart, each is measured on its own");
  v("max_impacts", &MeasureConfig::max_impacts,
    "At most this many impacts, the loudest, are measured");
  v("impact_within_db", &MeasureConfig::impact_within_db,
    "Onsets this much quieter than the loudest are taken for other sounds, not impacts");
  v("pair_threshold", &MeasureConfig::pair_threshold,
    "MAVNet: probability above which a frame is paired with the impact sound");
  v("event", &MeasureConfig::event,
    "auto (impacts; flashes when no impact gives a depth), impact, or flash (a luminance step "
    "and its bang seconds later)");
  v("flash_min_distance_m", &MeasureConfig::flash_min_distance_m,
    "Flash events: the bang is searched from this distance's delay after the flash");
  v("flash_max_distance_m", &MeasureConfig::flash_max_distance_m,
    "Flash events: ... and up to this distance's delay (10 km: 29 s at 20 °C)");
  v("overlay", &MeasureConfig::overlay,
    "Write the clip (.mp4/.mov) with the object's box, contact frame and depth drawn on it");
  v("plot", &MeasureConfig::plot,
    "Write a timeline (.png): the waveform with the onsets, the object's track with its fits");
  v("scene_depth", &MeasureConfig::scene_depth,
    "Write the whole scene's metric depth map: a monocular network's map scaled to the "
    "impacts' depths (.png: 16-bit depth x 256, KITTI's convention; .tif: float metres)");
  v("scene_model", &MeasureConfig::scene_model,
    "The monocular network for --scene-depth: an fbd-train monodepth model or a TorchScript "
    "file (default: the monodepth run in --models)");
  v("scene_anchor", &MeasureConfig::scene_anchor,
    "Whose depths anchor the scene's map: physics or learned");
  v("scene_region", &MeasureConfig::scene_region,
    "Where the network is read at an impact: object (its box) or below (the surface under it)");
  v("scene_frame_width", &MeasureConfig::scene_frame_width,
    "Width the frame is fed to the network at (0: 256 for an fbd-train model, as the builder's "
    "frames; the clip's own for TorchScript)");
  v("scene_output", &MeasureConfig::scene_output,
    "A TorchScript network's map: metric, relative or inverse (depth)");
  v("scene_input_width", &MeasureConfig::scene_input_width,
    "A TorchScript network's input width (0: the frame's, rounded to --scene-multiple-of)");
  v("scene_input_height", &MeasureConfig::scene_input_height,
    "A TorchScript network's input height (0: the frame's, rounded to --scene-multiple-of)");
  v("scene_multiple_of", &MeasureConfig::scene_multiple_of,
    "A TorchScript network's stride: 14 for ViTs, 32 for most CNNs");
  v("scene_mean", &MeasureConfig::scene_mean,
    "A TorchScript network's input normalisation: mean of R, G, B in [0, 1]");
  v("scene_std", &MeasureConfig::scene_std, "... and std of R, G, B");
}

struct MeasuredEvent {
  std::string event = "impact";  // impact or flash
  int index = 0;                 // the impact (or flash), in time order
  int fps = 0;
  std::string method;  // physics or learned
  std::optional<double> t_video_s, t_audio_s;
  std::optional<double> depth_m;
  double uncertainty_m = 0;   // from the contact's timing spread and the offset's
  int box[4] = {0, 0, 0, 0};  // x, y, w, h in source pixels (zeros: unknown)
  std::string quality;        // good, fair, poor: the contact timing's (flash: both SNRs)
  std::string reason;         // why there is no depth (only in notes: events all have one)
  // The impact was heard in one octave band alone (audio/band_onsets.h): its
  // audio time lags by that band's slower rise, not only by the device.
  bool audio_in_one_band = false;
};

struct Measurement {
  std::string clip;
  double temperature_c = 20;
  std::string temperature_source;  // "--temperature-c", "rig", "default"
  double speed_of_sound_mps = 0;
  double av_offset_s = 0, av_offset_spread_s = 0;
  std::string offset_source;          // "rig" or "none (assumed 0)"
  int impacts = 0;                    // impact groups heard (in the window)
  int flashes = 0;                    // flashes seen (when the flash path ran)
  std::vector<MeasuredEvent> events;  // one per impact, rate and method that gave a depth
  std::vector<std::string> notes;     // for stderr: why there is no event, warnings
  // Where the time went, in order (open, audio, impacts, decode, masks,
  // timing, depth): for -v and the speed benchmark.
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::vector<EventTrace> traces;   // per impact and method with an object: for the drawings
  std::optional<SceneDepth> scene;  // with --scene-depth: the anchored map, or why there is none
  std::string scene_model;          // the network that made it
  std::string scene_file;           // where the app writes it (--scene-depth)
};

// `temperature_given`: --temperature-c was set (it wins over the rig's).
// Throws fbd::Error (input) naming the file for an unreadable clip, a clip
// without an audio stream, a bad window or method, or a runs folder without
// the models the method needs.
Measurement measure(const MeasureConfig& config, bool temperature_given);

// Writes through a temporary name. JSON: {"clip", "temperature_c",
// "speed_of_sound_mps", "av_offset_s", "offset_source", "events": [...]}.
void write_measurement_json(const std::filesystem::path& path, const Measurement& m);
void write_measurement_csv(const std::filesystem::path& path, const Measurement& m);
std::string measurement_table(const Measurement& m);  // for stdout

}  // namespace fbd::infer
