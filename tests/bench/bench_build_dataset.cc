// fbd-build-dataset speed and size: clips/min, the ratio of the build time to
// the floor measured on the same clips in the same run — decoding every frame
// and the audio track, which any builder must pay — and the store's bytes per
// sequence. The mean mask IoU of the build report comes along as a quality
// counter. By default on a few simulated tiny-profile clips; --manifest runs
// it on a dataset of one's own (scripts/bench-build-dataset.sh: the
// quickstart's clips).
//
//   bench_build_dataset [--clips=N] [--manifest=CSV --rig=TOML] [benchmark flags]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/core/log.h"
#include "fbd/dataset/builder.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/sim/dataset_writer.h"

namespace {
namespace fs = std::filesystem;

int g_clips = 4;
fs::path g_manifest, g_rig;  // a given dataset instead of the simulated one

fs::path scratch() {
  return fs::temp_directory_path() / ("fbd_bench_build_" + std::to_string(::getpid()));
}

// The recording day, simulated once per process.
const fs::path& day() {
  static const fs::path folder = [] {
    fbd::sim::SimulationConfig s = fbd::sim::simulation_profile("tiny");
    s.out = scratch() / "day";
    s.clips = g_clips;
    fs::remove_all(s.out);
    const auto summary = fbd::sim::simulate_dataset(s);
    if (!summary.failed.empty())
      fbd::log::warn("bench: simulation failed: ", summary.failed.front());
    return s.out;
  }();
  return folder;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

fs::path manifest_path() {
  return g_manifest.empty() ? day() / "manifest.csv" : g_manifest;
}
fs::path rig_path() {
  return g_manifest.empty() ? day() / "rig.toml" : g_rig;
}

// Decoding all clips of the manifest: every frame and the audio at the store's rate.
double decode_floor_s() {
  const fbd::io::Manifest m = fbd::io::read_manifest(manifest_path());
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& e : m.entries) {
    fbd::io::MediaReader reader(m.resolve(e.video));
    benchmark::DoNotOptimize(reader.read_video());
    benchmark::DoNotOptimize(reader.read_audio(48000));
  }
  return seconds_since(t0);
}

double mean_report_iou(const fs::path& out) {
  const fbd::io::CsvTable t = fbd::io::CsvTable::read(out / "report.csv");
  double sum = 0;
  int n = 0;
  for (size_t r = 0; r < t.rows(); ++r) {
    const auto v = t.number(r, "mask_iou");
    if (v) sum += *v, ++n;
  }
  return n > 0 ? sum / n : -1.0;
}

void BM_BuildDataset(benchmark::State& state) {
  fbd::log::set_level(fbd::log::Level::kWarn);
  const fs::path out = scratch() / "store";
  fbd::dataset::BuildConfig c;
  c.manifest = manifest_path();
  c.rig = rig_path();
  c.out = out;
  c.keep_going = true;
  double build_s = 0;
  int clips = 0, failed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(out);  // a rerun would skip complete clips
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const fbd::dataset::BuildSummary s = fbd::dataset::build_dataset(c);
    build_s += seconds_since(t0);
    clips += s.clips;
    failed += static_cast<int>(s.failed.size());
  }
  const double floor_s = decode_floor_s();
  const double per_run_s = build_s / static_cast<double>(state.iterations());
  state.counters["clips_per_min"] = 60.0 * clips / std::max(build_s, 1e-9);
  state.counters["x_decode_floor"] = per_run_s / std::max(floor_s, 1e-9);
  state.counters["failed"] = failed;
  state.counters["mask_iou"] = mean_report_iou(out);
  // Everything the build leaves on disk (the parts are gone after assembly).
  uint64_t bytes = 0;
  for (const auto& f : fs::recursive_directory_iterator(out))
    if (f.is_regular_file()) bytes += f.file_size();
  const auto sequences =
      fbd::io::H5Store::open_read(out / "store.h5").read_strings("/index/sequences").size();
  state.counters["MB_on_disk"] = static_cast<double>(bytes) / 1e6;
  state.counters["MB_per_sequence"] =
      static_cast<double>(bytes) / 1e6 / static_cast<double>(std::max<size_t>(sequences, 1));
}
BENCHMARK(BM_BuildDataset)->Unit(benchmark::kSecond)->Iterations(1);

// The floor alone, for reading off clips/min of decoding.
void BM_DecodeClips(benchmark::State& state) {
  double s = 0;
  for (auto _ : state) s += decode_floor_s();
  const double clips = static_cast<double>(fbd::io::read_manifest(manifest_path()).entries.size());
  state.counters["clips_per_min"] =
      60.0 * clips * static_cast<double>(state.iterations()) / std::max(s, 1e-9);
}
BENCHMARK(BM_DecodeClips)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--clips=", 8) == 0) {
      g_clips = std::max(1, std::atoi(argv[i] + 8));
    } else if (std::strncmp(argv[i], "--manifest=", 11) == 0) {
      g_manifest = argv[i] + 11;
    } else if (std::strncmp(argv[i], "--rig=", 6) == 0) {
      g_rig = argv[i] + 6;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(scratch());
  return 0;
}
