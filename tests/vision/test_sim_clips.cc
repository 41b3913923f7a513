// The stage on fbd-simulate clips (rendered, encoded H.264, decoded) against
// the exact contact times in their truth files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../support/temp_dir.h"
#include "fbd/core/log.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/sim_config.h"
#include "fbd/vision/video_events.h"
#include "sim_clip.h"

namespace fbd::vision {
namespace {

// |error| (ms) of the detection nearest each true contact (within a frame
// period); contacts without one are left out and counted by the caller.
std::vector<double> clip_errors_ms(const testing::SimClip& clip, const VideoEventOptions& options,
                                   double period_s) {
  const VideoEventResult r = detect_video_events(clip.frames, options);
  std::vector<double> out;
  for (const auto& te : clip.truth.events) {
    double best = 1e9;
    for (const VideoEvent& ev : r.events)
      best = std::min(best, std::abs(ev.t_video_s - te.t_contact_s) * 1e3);
    if (best < period_s * 1e3) out.push_back(best);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

TEST(SimClipsTest, FreeFallContactsAt240And30Fps) {
  fbd::testing::TempDir dir;
  sim::SimulationConfig c = sim::simulation_profile("tiny");
  c.out = dir.path();
  c.clips = 5;
  c.motions = {"free_fall"};
  c.multi_collision_share = 0;
  c.lidar = false;
  c.seed = 3;
  log::set_level(log::Level::kWarn);
  ASSERT_GE(sim::simulate_dataset(c).generated, 2);
  const io::Manifest manifest = io::read_manifest(dir / "manifest.csv");
  std::vector<double> err240, err30;
  for (const auto& entry : manifest.entries) {
    for (int step : {1, 8}) {
      const testing::SimClip clip = testing::load_sim_clip(dir.path(), entry, step);
      VideoEventOptions o;
      o.fine.masks_exact = true;  // the simulator's truth masks
      o.fine.readout_s = clip.truth.readout_s;
      o.fine.exposure_s = clip.truth.exposure_s;
      const auto errs = clip_errors_ms(clip, o, step / clip.truth.fps);
      for (double e : errs) (step == 1 ? err240 : err30).push_back(e);
      std::string list;
      for (double e : errs) list += std::to_string(e) + " ";
      std::printf("%s %s step %d truth %zu errors_ms %s\n", entry.clip_id.c_str(),
                  entry.object.c_str(), step, clip.truth.events.size(), list.c_str());
    }
  }
  ASSERT_FALSE(err240.empty());
  EXPECT_LT(median(err240), 1.0);
  // 30 fps: every 8th frame of the same clips (320×180, objects ~24 px,
  // H.264); most contacts keep three frames on each side.
  ASSERT_GE(err30.size(), 3u);
  EXPECT_LT(median(err30), 2.0);
}

}  // namespace
}  // namespace fbd::vision
