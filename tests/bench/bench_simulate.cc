// Simulator speed: clips/s and frames/s for one clip of the tiny and quick
// profiles, and the ratio to the floor measured in the same run — encoding the
// same number of frames with the same encoder, which any simulator must pay.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "fbd/core/log.h"
#include "fbd/core/time_base.h"
#include "fbd/io/media_writer.h"
#include "fbd/sim/clip_generator.h"
#include "fbd/sim/scenario.h"

namespace {
namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path p = fs::temp_directory_path() / "fbd_bench_simulate";
  fs::create_directories(p / "clips");
  fs::create_directories(p / "lidar");
  fs::create_directories(p / "truth");
  return p;
}

double encode_floor_s(const fbd::sim::SimulationConfig& c, int64_t frames) {
  fbd::io::MediaWriterConfig wc;
  wc.width = c.width;
  wc.height = c.height;
  wc.preset = c.preset;
  wc.crf = c.crf;
  wc.encoder_threads = 1;
  cv::Mat img(c.height, c.width, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, {9, 9}, 3);
  const auto t0 = std::chrono::steady_clock::now();
  {
    fbd::io::MediaWriter w(scratch() / "floor.mov", wc);
    std::vector<float> audio(200, 0.0f);
    for (int64_t k = 0; k < frames; ++k) {
      cv::Mat shifted;
      cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, k % 7, 0, 1, k % 5);
      cv::warpAffine(img, shifted, m, img.size());
      w.write_frame(shifted);
      w.write_audio(audio.data(), audio.size());
    }
    w.finish();
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_SimulateClip(benchmark::State& state, const char* profile) {
  fbd::log::set_level(fbd::log::Level::kWarn);
  fbd::sim::SimulationConfig c = fbd::sim::simulation_profile(profile);
  c.out = scratch();
  c.clips = 16;
  const fbd::sim::ClipGenerator gen(c, nullptr);
  int index = 0;
  int64_t frames = 0;
  double sim_s = 0;
  for (auto _ : state) {
    const fbd::sim::ClipPlan plan = fbd::sim::plan_clip(c, index++ % c.clips);
    const auto t0 = std::chrono::steady_clock::now();
    gen.generate(plan);
    sim_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    frames += static_cast<int64_t>(plan.duration_s * c.fps);
  }
  const double floor = encode_floor_s(c, frames / std::max<int64_t>(1, state.iterations()));
  state.counters["clips_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["x_encode_floor"] = sim_s / state.iterations() / floor;
}
BENCHMARK_CAPTURE(BM_SimulateClip, tiny, "tiny")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateClip, quick, "quick")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
