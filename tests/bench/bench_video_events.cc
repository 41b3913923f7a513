// Time per event of the fine stage at 240/120/60/30 fps, for both ways of
// following the object: flow (from the anchor to 2k frames, per-pixel fits,
// robust intersection) and the mask centroid (no flow). Reported besides a
// floor measured in the same run: one DIS flow on the same ROI.
#include <benchmark/benchmark.h>

#include <chrono>

#include "../vision/synthetic_clip.h"
#include "fbd/vision/video_events.h"

namespace {

using fbd::vision::testing::make_synthetic_clip;
using fbd::vision::testing::SyntheticMotion;

SyntheticMotion motion_at(double fps) {
  SyntheticMotion m;
  m.fps = fps;
  m.frames = 14;
  m.width = 640;
  m.height = 360;
  m.radius_px = 20;
  m.contact_px = {320, 200};
  m.t_contact_s = 6.4 / fps;
  m.v_in_px_s = {0.1 * fps * 10, fps * 3};  // about 3 px per frame down
  m.v_out_px_s = {0.1 * fps * 10, -fps * 2};
  m.noise_dn = 2;
  return m;
}

void BM_FineStagePerEvent(benchmark::State& state) {
  const double fps = static_cast<double>(state.range(0));
  const auto frames = make_synthetic_clip(motion_at(fps));
  fbd::vision::VideoEventOptions options;
  options.fine.track =
      state.range(1) ? fbd::vision::TrackSource::kCentroid : fbd::vision::TrackSource::kFlow;
  state.SetLabel(fbd::vision::to_string(options.fine.track));
  auto flow = fbd::vision::make_optical_flow(options.flow);
  std::vector<cv::Point2d> pos;
  std::vector<double> t;
  std::vector<bool> valid;
  for (const auto& f : frames) {
    pos.push_back(fbd::vision::object_centroid(f));
    t.push_back(f.t_s);
    valid.push_back(fbd::vision::object_in_view(f));
  }
  const auto coarse = fbd::vision::find_collision_windows(pos, t, valid);
  if (coarse.windows.empty()) {
    state.SkipWithError(("no window: " + coarse.reason).c_str());
    return;
  }
  const auto& w = coarse.windows.front();
  // Floor: one DIS flow on the ROI the fine stage uses (object boxes + margin).
  cv::Rect roi = fbd::vision::object_bbox(frames[w.frame_before]);
  for (int j = w.frame_before - 2; j <= w.frame_after + 2; ++j)
    roi |= fbd::vision::object_bbox(frames[j]);
  roi = cv::Rect(roi.x - 16, roi.y - 16, roi.width + 32, roi.height + 32);
  const int reps = 50;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i)
    benchmark::DoNotOptimize(
        flow->compute_roi(frames[w.frame_before].bgr, frames[w.frame_after].bgr, roi));
  const double floor_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      reps;
  double total_ms = 0;
  int64_t events = 0;
  for (auto _ : state) {
    const auto s0 = std::chrono::steady_clock::now();
    auto r = fbd::vision::intersect_motion(frames, w, *flow, options.fine);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
    benchmark::DoNotOptimize(r);
    ++events;
  }
  state.counters["ms_per_event"] = total_ms / events;
  state.counters["floor_dis_ms"] = floor_ms;
  state.counters["ratio_to_floor"] = total_ms / events / floor_ms;
  state.counters["roi_px"] = roi.area();
}
BENCHMARK(BM_FineStagePerEvent)
    ->ArgsProduct({{240, 120, 60, 30}, {0, 1}})
    ->ArgNames({"fps", "centroid"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
