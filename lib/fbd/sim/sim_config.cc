#include "fbd/sim/sim_config.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/sim/catalog.h"
#include "fbd/sim/material.h"
#include "fbd/sim/scene.h"

namespace fbd::sim {
namespace fs = std::filesystem;

std::vector<std::string> simulation_profile_names() { return {"tiny", "quick", "paper"}; }

SimulationConfig simulation_profile(const std::string& name) {
  SimulationConfig c;
  c.profile = name;
  if (name == "tiny") {
    // Seconds to generate: small frames, short clips, short scans.
    c.clips = 12;
    c.width = 320;
    c.height = 180;
    c.duration_s = 0.5;
    c.distance_max_m = 30.0;
    c.lidar_duration_s = 0.3;
    c.preset = "ultrafast";
  } else if (name == "quick") {
    // Defaults of SimulationConfig: the quickstart's few minutes on 2 cores.
  } else if (name == "paper") {
    // The study: ~3000 clips at 720p, 40–120 frames around each collision,
    // a few seconds of anchor scan per clip.
    c.clips = 3000;
    c.width = 1280;
    c.height = 720;
    c.duration_s = 0.9;
    c.lidar_duration_s = 3.0;
    c.video_bitrate_mbps = 30.0;
    c.preset = "fast";
  } else {
    throw_input_error(name, "unknown profile (valid: tiny, quick, paper)", "profile");
  }
  return c;
}

namespace {

void require(bool ok, const std::string& field, const std::string& reason) {
  if (!ok) throw_input_error(field, reason);
}

void check_range(double lo, double hi, const std::string& lo_name, const std::string& hi_name) {
  require(std::isfinite(lo) && std::isfinite(hi), lo_name, "must be a finite number");
  require(lo <= hi, lo_name, lo_name + " (" + std::to_string(lo) + ") exceeds " + hi_name + " (" +
                                 std::to_string(hi) + ")");
}

void check_share(double v, const std::string& name) {
  require(std::isfinite(v) && v >= 0.0 && v <= 1.0, name, "must be a share between 0 and 1");
}

void check_writable_folder(const fs::path& out) {
  require(!out.empty(), "--out", "an output folder is required");
  std::error_code ec;
  if (fs::exists(out, ec)) {
    require(fs::is_directory(out, ec), out.string(), "output exists and is not a folder");
    require(::access(out.c_str(), W_OK) == 0, out.string(), "output folder is not writable");
    return;
  }
  // The nearest existing parent must be writable for the folder to be created.
  fs::path parent = fs::absolute(out, ec).parent_path();
  while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
  require(!parent.empty() && fs::is_directory(parent, ec) && ::access(parent.c_str(), W_OK) == 0,
          out.string(), "cannot create the output folder here (no write permission)");
}

}  // namespace

void validate(const SimulationConfig& c) {
  simulation_profile(c.profile);  // throws for an unknown profile
  check_writable_folder(c.out);
  require(c.clips > 0, "clips", "must be at least 1");
  require(c.width >= 64 && c.height >= 64 && c.width % 2 == 0 && c.height % 2 == 0, "width/height",
          "frame size must be even and at least 64x64");
  require(std::isfinite(c.fps) && c.fps > 0, "fps", "must be positive, got " + std::to_string(c.fps));
  require(c.fps <= 1000, "fps", "above 1000 fps is not a phone camera");
  require(c.duration_s > 0, "duration-s", "must be positive");
  require(c.hfov_deg > 5 && c.hfov_deg < 150, "hfov-deg", "must lie in (5, 150) degrees");
  require(c.zoom == 0 || c.zoom >= 1, "zoom", "must be 0 (automatic) or at least 1");
  require(c.max_zoom >= 1, "max-zoom", "must be at least 1");
  require(c.readout_ms >= 0 && c.readout_ms < 1000.0 / c.fps, "readout-ms",
          "must be non-negative and shorter than one frame");
  require(c.exposure_ms >= 0 && c.exposure_ms <= 1000.0 / c.fps, "exposure-ms",
          "must be non-negative and at most one frame");
  for (double r : c.fps_mix) {
    require(std::isfinite(r) && r > 0 && r <= 1000, "fps-mix",
            "every rate must lie in (0, 1000] fps, got " + std::to_string(r));
    // Each clip's readout and (fixed) exposure must fit its own frame period.
    require(c.readout_ms < 1000.0 / r, "readout-ms",
            "must be shorter than one frame at every rate of fps-mix (" + std::to_string(r) +
                " fps: " + std::to_string(1000.0 / r) + " ms)");
    require(c.auto_exposure || c.exposure_ms <= 1000.0 / r, "exposure-ms",
            "must be at most one frame at every rate of fps-mix (" + std::to_string(r) +
                " fps), or use auto-exposure");
  }
  require(c.min_frames_before_contact >= 0 && c.min_frames_before_contact <= 100,
          "min-frames-before-contact", "must lie in [0, 100]");
  require(std::isfinite(c.no_zoom_min_object_px) && c.no_zoom_min_object_px >= 0,
          "no-zoom-min-object-px", "must be non-negative");
  require(std::isfinite(c.shake_px) && c.shake_px >= 0 &&
              c.shake_px <= 0.1 * std::min(c.width, c.height),
          "shake-px", "must lie between 0 and a tenth of the frame's smaller side");
  require(c.container == "mov" || c.container == "mp4", "container", "must be mov or mp4");
  require(c.audio_codec == "aac" || c.audio_codec == "pcm" || c.audio_codec == "alac",
          "audio-codec", "must be aac, pcm or alac");
  require(!(c.audio_codec == "pcm" && c.container == "mp4"), "audio-codec",
          "PCM audio needs the mov container (use alac for lossless MP4)");
  require(c.distance_min_m > 0, "distance-min-m", "distance must be positive");
  require(c.distance_max_m <= 65.0, "distance-max-m", "the simulator covers distances up to 65 m");
  check_range(c.distance_min_m, c.distance_max_m, "distance-min-m", "distance-max-m");
  check_range(c.snr_db_min, c.snr_db_max, "snr-db-min", "snr-db-max");
  require(c.temperature_c > -40 && c.temperature_c < 60, "temperature-c", "must lie in (-40, 60) °C");
  require(c.temperature_spread_c >= 0, "temperature-spread-c", "must be non-negative");
  require(c.av_offset_std_ms >= 0, "av-offset-std-ms", "must be non-negative");
  require(std::abs(c.av_offset_mean_ms) < 100, "av-offset-mean-ms", "must lie within ±100 ms");
  for (auto [v, n] : {std::pair{c.distractor_share, "distractor-share"},
                      std::pair{c.human_motion_share, "human-motion-share"},
                      std::pair{c.multi_collision_share, "multi-collision-share"},
                      std::pair{c.distractor_sound_share, "distractor-sound-share"},
                      std::pair{c.sample_share, "sample-share"},
                      std::pair{c.no_zoom_share, "no-zoom-share"},
                      std::pair{c.global_shutter_share, "global-shutter-share"},
                      std::pair{c.shake_share, "shake-share"},
                      std::pair{c.clutter_share, "clutter-share"}})
    check_share(v, n);
  for (const auto& m : c.materials) parse_material(m);
  for (const auto& o : c.objects) find_object(o);
  for (const auto& m : c.motions)
    require(m == "free_fall" || m == "walking" || m == "hammer", "motions",
            "unknown motion '" + m + "' (valid: free_fall, walking, hammer)");
  for (const auto& e : c.environments) parse_environment(e);
  require(c.lidar_duration_s > 0, "lidar-duration-s", "must be positive");
  require(c.lidar_range_noise_m >= 0, "lidar-range-noise-m", "must be non-negative");
  require(c.lidar_offset_m.size() == 3, "lidar-offset-m", "needs three numbers (x, y, z in metres)");
  if (!c.sample_folder.empty()) {
    std::error_code ec;
    require(fs::is_directory(c.sample_folder, ec) && ::access(c.sample_folder.c_str(), R_OK | X_OK) == 0,
            c.sample_folder.string(), "sample folder does not exist or cannot be read");
  }
}

std::string to_config_text(const SimulationConfig& config) {
  ConfigText text;
  text.comment("fbd-simulate settings of this dataset (read back with --config)");
  visit_simulation_fields([&](const char* name, auto member, const char*) {
    if (std::string(name) != "out") text.add(name, config.*member);
  });
  return text.str();
}

}  // namespace fbd::sim
