#include "fbd/sim/dataset_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <tuple>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/parallel.h"
#include "fbd/core/progress.h"
#include "fbd/io/manifest.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"
#include "fbd/sim/camera_model.h"
#include "fbd/sim/clip_generator.h"
#include "fbd/sim/scenario.h"

namespace fbd::sim {
namespace fs = std::filesystem;

namespace {

// A config text's settings by key, without comments and the clip count: the
// settings that change what a clip looks like (a rerun into the same folder
// may only grow the count).
std::map<std::string, std::string> settings_by_key(const std::string& config_text) {
  std::istringstream in(config_text);
  std::string line;
  std::map<std::string, std::string> out;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("clips =", 0) == 0) continue;
    out[line.substr(0, line.find(" = "))] = line;
  }
  return out;
}

void check_resume_settings(const SimulationConfig& c) {
  const fs::path settings = c.out / "simulate.toml";
  if (!fs::exists(settings)) return;
  const auto old = settings_by_key(read_text_file(settings));
  const auto now = settings_by_key(to_config_text(c));
  // A key the older dataset lacks is an option added since; its default
  // leaves the clips as they were.
  const auto defaults = settings_by_key(to_config_text(simulation_profile(c.profile)));
  bool same = true;
  for (const auto& [key, line] : old) same &= now.count(key) && now.at(key) == line;
  for (const auto& [key, line] : now)
    same &= old.count(key) || (defaults.count(key) && defaults.at(key) == line);
  if (!same)
    throw_input_error(c.out.string(),
                      "holds a dataset simulated with other settings (see its "
                      "simulate.toml); use another --out or the same settings");
}

// A camera name for a clip's readout and exposure when they differ from the
// configured ones ("640x360_zoom1_global_exp16.67ms"); the plain name otherwise.
std::string camera_name(const SimulationConfig& c, const std::string& base, double readout_s,
                        double exposure_s) {
  auto ms = [](double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4gms", s * 1e3);
    return std::string(buf);
  };
  std::string name = base;
  if (readout_s != c.readout_ms * 1e-3)
    name += readout_s == 0 ? "_global" : "_readout" + ms(readout_s);
  if (exposure_s != c.exposure_ms * 1e-3) name += "_exp" + ms(exposure_s);
  return name;
}

io::Rig make_rig(const SimulationConfig& c, const std::vector<ClipPlan>& plans) {
  io::Rig rig;
  rig.temperature_c = c.temperature_c;
  rig.hfov_deg = c.hfov_deg;
  // One camera per zoom, readout and exposure in use.
  using Key = std::tuple<double, double, double>;
  auto key = [](const ClipPlan& p) { return Key{p.zoom, p.readout_s, p.exposure_s}; };
  std::map<Key, std::string> names;
  for (const ClipPlan& p : plans) {
    if (names.count(key(p))) continue;
    CameraOptions o;
    o.width_px = c.width;
    o.height_px = c.height;
    o.hfov_deg = c.hfov_deg;
    o.zoom = p.zoom;
    const CameraModel cam(o);
    io::CameraIntrinsics k = io::default_intrinsics(c.width, c.height, c.hfov_deg, p.zoom);
    k.fx_px = k.fy_px = cam.focal_px();
    k.cx_px = cam.cx_px();
    k.cy_px = cam.cy_px();
    k.rolling_shutter_readout_s = p.readout_s;
    k.exposure_s = p.exposure_s;
    k.name = camera_name(c, k.name, p.readout_s, p.exposure_s);
    names[key(p)] = k.name;
    rig.cameras.push_back(k);
  }
  // The most used camera is the default; the others are listed per clip.
  std::map<std::string, int> uses;
  for (const ClipPlan& p : plans) uses[names[key(p)]]++;
  rig.default_camera = std::max_element(uses.begin(), uses.end(), [](auto& a, auto& b) {
                         return a.second < b.second;
                       })->first;
  for (const ClipPlan& p : plans)
    if (names[key(p)] != rig.default_camera) rig.clip_camera[p.clip_id] = names[key(p)];
  rig.lidar_to_camera_translation_m = {c.lidar_offset_m[0], c.lidar_offset_m[1],
                                       c.lidar_offset_m[2]};
  return rig;
}

bool clip_complete(const SimulationConfig& c, const ClipPaths& p) {
  for (const fs::path& f : {p.truth, p.video, p.lidar, p.mask, p.pcd})
    if (!f.empty() && !fs::exists(c.out / f)) return false;
  return true;
}

}  // namespace

SimulationSummary simulate_dataset(const SimulationConfig& config) {
  validate(config);
  check_resume_settings(config);
  std::shared_ptr<const SampleLibrary> samples;
  if (!config.sample_folder.empty())
    samples = std::make_shared<SampleLibrary>(SampleLibrary::load(config.sample_folder));
  for (const char* sub : {"clips", "lidar", "truth"}) fs::create_directories(config.out / sub);
  write_text_file_atomic(config.out / "simulate.toml", to_config_text(config));

  std::vector<ClipPlan> plans;
  for (int i = 0; i < config.clips; ++i) plans.push_back(plan_clip(config, i));
  io::write_rig(config.out / "rig.toml", make_rig(config, plans));

  const ClipGenerator generator(config, samples);
  std::vector<std::optional<io::ManifestEntry>> rows(plans.size());
  SimulationSummary summary;
  std::mutex mutex;
  log::info("simulating ", plans.size(), " clips into ", config.out.string(), " (profile ",
            config.profile, ", seed ", config.seed, ")");
  Progress progress("simulate", static_cast<int64_t>(plans.size()), "clips");
  const auto errors = parallel_for(static_cast<int64_t>(plans.size()), [&](int64_t i) {
    const ClipPlan& plan = plans[static_cast<size_t>(i)];
    const ClipPaths paths = clip_paths(config, plan.clip_id);
    if (clip_complete(config, paths)) {
      rows[static_cast<size_t>(i)] = io::read_truth(config.out / paths.truth).entry;
      std::lock_guard<std::mutex> lock(mutex);
      ++summary.skipped;
    } else {
      rows[static_cast<size_t>(i)] = generator.generate(plan);
      std::lock_guard<std::mutex> lock(mutex);
      ++summary.generated;
    }
    progress.advance();
  });
  progress.finish();

  std::vector<io::ManifestEntry> entries;
  for (size_t i = 0; i < plans.size(); ++i) {
    if (errors[i]) {
      std::string reason;
      try {
        std::rethrow_exception(errors[i]);
      } catch (const std::exception& e) {
        reason = e.what();
      }
      log::error(plans[i].clip_id, ": ", reason);
      summary.failed.push_back(plans[i].clip_id + ": " + reason);
      continue;
    }
    io::ManifestEntry e = *rows[i];
    if (!config.manifest_distances) e.distance_m.reset();
    entries.push_back(e);
  }
  io::write_manifest(config.out / "manifest.csv", entries);
  log::info("wrote ", entries.size(), " clips (", summary.generated, " new, ", summary.skipped,
            " already complete, ", summary.failed.size(),
            " failed): ", (config.out / "manifest.csv").string());
  return summary;
}

}  // namespace fbd::sim
