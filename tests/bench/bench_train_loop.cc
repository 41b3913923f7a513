// What fbd-train's loop costs over the bare math, per task: (a) samples/s of
// train() on a synthetic store written here (metrics.csv's per-epoch
// seconds, no validation), (b) samples/s of forward, loss, backward and an
// Adam step of the same network (make_task on the same store) over batches
// prepared once and held in memory. overhead = (a)'s time per sample / (b)'s
// − 1; the project's aim is at most 10 %. Two more columns say where the
// difference may go: the task's loss() with its metric sums instead of the
// bare loss, and the time to read and prepare the epoch's batches on one
// thread (what the loader thread has to hide).
//
//   bench_train_loop [--task=all|audio|mavnet|depth] [--epochs=N] [--threads=N]
//                    [--reps=N] [--batch=N] [--scale=X] [--profile=study|quick] [--quick]
//                    [--out=DIR]
//                    [--markdown=FILE]
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "fbd/core/log.h"
#include "fbd/core/threads.h"
#include "fbd/models/audio_encoder.h"
#include "fbd/models/mavnet.h"
#include "fbd/train/depth_model.h"
#include "fbd/train/epoch_plan.h"
#include "fbd/train/train_task.h"
#include "fbd/train/trainer.h"
#include "fbd/train/training_store.h"
#include "tiny_store.h"

namespace {

namespace fs = std::filesystem;
namespace F = torch::nn::functional;
using fbd::train::MetricSums;
using fbd::train::TensorMap;
using fbd::train::TrainConfig;
using fbd::train::testing::TinyStoreOptions;

struct Options {
  std::vector<std::string> tasks{"audio", "mavnet", "depth"};
  int epochs = 1;
  int threads = 2;
  int reps = 2;
  int batch = 32;
  double scale = 1;               // × the rows of each task's store
  std::string profile = "study";  // fbd-train's profile: the networks' sizes
  bool quick = false;             // tiny networks and stores: the smoke test
  fs::path out;
  fs::path markdown;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int scaled(int n, double scale) {
  return std::max(1, static_cast<int>(std::lround(n * scale)));
}

// Each task's store and network. Networks at train_config.h's defaults (the
// study's sizes) and clips at the builder's defaults (impact 0.0667 s, depth
// 0.25 s at 48 kHz), except MAVNet's crop: 64 px instead of 128, to keep an
// epoch a few seconds on 2 cores. Rows are sized for ~a few seconds an epoch.
struct Setup {
  TinyStoreOptions store;
  TrainConfig config;
};

Setup setup_for(const std::string& task, const Options& o) {
  Setup s;
  s.store.impact_samples = 3200;
  s.store.depth_samples = 12000;
  s.store.video_sample = 960;
  s.store.pairs_per_sequence = 1;
  s.store.multi = false;
  TrainConfig& c = s.config;
  c = fbd::train::train_profile(o.profile, task);
  c.task = task;
  c.epochs = o.epochs;
  c.batch_size = o.batch;
  c.val_share = 0;  // validation is extra forward passes, not the loop's overhead
  c.patience = 0;
  c.lr_patience = 1000;
  c.seed = 3;
  if (task == "audio") {
    s.store.sequences = scaled(322, o.scale) + 2;  // one row per training sequence
  } else if (task == "mavnet") {
    s.store.crop = 64;
    s.store.pairs_per_sequence = 4;  // 8 rows per sequence
    s.store.multi = true;
    s.store.sequences = scaled(24, o.scale) + 2;
  } else {
    s.store.sequences = scaled(512, o.scale) + 2;  // 2 rows per sequence
  }
  if (o.quick) {
    s.store.impact_samples = 1024;
    s.store.depth_samples = 2048;
    s.store.video_sample = 480;
    s.store.crop = 32;
    s.store.sequences = std::max(o.batch, 8) + 4;
    fbd::train::testing::use_tiny_networks(c);
  }
  return s;
}

// The bare math: the loss the task trains on, without its metric sums.
at::Tensor bare_loss(const std::string& task, torch::nn::Module& net, const TensorMap& b) {
  if (task == "audio") {
    auto& m = dynamic_cast<fbd::models::AudioEncoderImpl&>(net);
    return F::cross_entropy(m.classify(b.at("audio")).material, b.at("material"));
  }
  if (task == "mavnet") {
    auto& m = dynamic_cast<fbd::models::MavNetImpl&>(net);
    const auto out = m.forward(b.at("rgbf"), b.at("audio"));
    const at::Tensor& valid = b.at("valid_rows");  // found when the batch was prepared
    at::Tensor loss = F::binary_cross_entropy_with_logits(out.label_logit, b.at("label"));
    if (valid.numel() > 0)
      loss = loss + F::binary_cross_entropy_with_logits(out.mask_logits.index_select(0, valid),
                                                        b.at("mask").index_select(0, valid));
    return loss;
  }
  auto& m = dynamic_cast<fbd::train::DepthModelImpl&>(net);
  const at::Tensor depth = m.depth_from_output(m.forward(b.at("input")), b.at("video_offset_m"));
  return (depth - b.at("distance_m")).pow(2).mean();
}

// The epoch's batches as the loader would hand them over: the same plan,
// the same reads, gathers and prepare (augmented). Returns the seconds it took.
double prepare_batches(const fbd::train::TrainTask& task, const TrainConfig& c, int64_t epoch,
                       size_t keep, std::vector<TensorMap>& batches, int64_t& steps) {
  std::vector<int64_t> rows(task.row_recordings().size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int64_t>(i);
  fbd::train::PlanOptions p;
  p.batch_size = c.batch_size;
  p.block_rows = c.read_block_rows;
  p.shuffle_blocks = c.shuffle_blocks;
  p.max_rows = c.samples_per_epoch;
  p.seed = c.seed;
  const auto plan = fbd::train::plan_epoch(rows, p, epoch);
  steps = fbd::train::batch_count(plan);
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& buffer : plan) {
    std::vector<TensorMap> parts;
    std::vector<int64_t> offset_of_read;
    int64_t offset = 0;
    for (const auto& [first, end] : buffer.reads) {
      parts.push_back(task.read_rows(first, end));
      offset_of_read.push_back(offset);
      offset += end - first;
    }
    TensorMap block;
    for (const auto& [name, t] : parts.front()) {
      std::vector<at::Tensor> pieces;
      for (const auto& part : parts) pieces.push_back(part.at(name));
      block[name] = at::cat(pieces, 0);
    }
    for (const auto& batch : buffer.batches) {
      std::vector<int64_t> at_rows;
      for (int64_t r : batch.rows)
        for (size_t k = 0; k < buffer.reads.size(); ++k)
          if (r >= buffer.reads[k].first && r < buffer.reads[k].second)
            at_rows.push_back(offset_of_read[k] + r - buffer.reads[k].first);
      const at::Tensor index = torch::tensor(at_rows, torch::kLong);
      TensorMap gathered;
      for (const auto& [name, t] : block) gathered[name] = t.index_select(0, index);
      TensorMap ready = task.prepare(std::move(gathered), batch.seed, true);
      if (batches.size() < keep) batches.push_back(std::move(ready));
    }
  }
  return seconds_since(t0);
}

struct Measured {
  double loop_s = 1e300, loop_samples = 0, train_wall_s = 1e300, loader_wait_s = 0;
  double bare_s = 1e300, metrics_s = 1e300, data_s = 1e300;
  int64_t bare_samples = 0;
  std::vector<double> loop_rate, bare_rate;  // per repetition
};

// (a): train() in a fresh run folder; seconds and rows from metrics.csv.
void run_loop(const TrainConfig& config, const fs::path& run, Measured& m) {
  fs::remove_all(run);
  TrainConfig c = config;
  c.out = run;
  const auto t0 = std::chrono::steady_clock::now();
  const fbd::train::TrainResult r = fbd::train::train(c);
  const double wall = seconds_since(t0);
  // train() turns SIGINT/SIGTERM into a checkpoint and a return; the
  // benchmark stops there instead of timing a partial run.
  if (r.interrupted) {
    std::fprintf(stderr, "bench_train_loop: interrupted\n");
    std::exit(130);
  }
  std::ifstream in(fbd::train::metrics_path(run));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) names.push_back(cell);
  }
  const auto col = [&](const std::string& n) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  double seconds = 0, samples = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    seconds += std::stod(cells.at(col("seconds")));
    samples += std::stod(cells.at(col("train_samples")));
  }
  m.loop_rate.push_back(samples / seconds);
  if (seconds < m.loop_s) {
    m.loop_s = seconds;
    m.loop_samples = samples;
    m.loader_wait_s = r.loader_wait_s;
  }
  m.train_wall_s = std::min(m.train_wall_s, wall);
}

// (b): the same network (make_task seeds it as train() does), the same
// number of steps and batch size, over batches held in memory. With
// `with_metrics`, the step calls the task's loss() and its metric sums.
double run_bare(const TrainConfig& config, const fbd::train::TrainingStore& store,
                const std::vector<TensorMap>& batches, int64_t steps, bool with_metrics) {
  auto task = fbd::train::make_task(config, store);
  const auto net = task->module();
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(config.learning_rate));
  MetricSums sums;
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < steps; ++i) {
    const TensorMap& b = batches[static_cast<size_t>(i) % batches.size()];
    optimizer.zero_grad();
    const at::Tensor loss = with_metrics ? task->loss(b, sums) : bare_loss(config.task, *net, b);
    loss.backward();
    optimizer.step();
  }
  return seconds_since(t0);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

bool starts_with(const std::string& s, const std::string& prefix, std::string* rest) {
  if (s.rfind(prefix, 0) != 0) return false;
  *rest = s.substr(prefix.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    if (starts_with(a, "--task=", &v)) {
      if (v != "all") o.tasks = {v};
    } else if (starts_with(a, "--epochs=", &v)) {
      o.epochs = std::stoi(v);
    } else if (starts_with(a, "--threads=", &v)) {
      o.threads = std::stoi(v);
    } else if (starts_with(a, "--reps=", &v)) {
      o.reps = std::stoi(v);
    } else if (starts_with(a, "--batch=", &v)) {
      o.batch = std::stoi(v);
    } else if (starts_with(a, "--profile=", &v)) {
      o.profile = v;
    } else if (starts_with(a, "--scale=", &v)) {
      o.scale = std::stod(v);
    } else if (starts_with(a, "--out=", &v)) {
      o.out = v;
    } else if (starts_with(a, "--markdown=", &v)) {
      o.markdown = v;
    } else if (a == "--quick") {
      o.quick = true;
    } else {
      std::cerr << "usage: bench_train_loop [--task=all|audio|mavnet|depth] [--epochs=N] "
                   "[--threads=N] [--reps=N] [--batch=N] [--scale=X] [--profile=study|quick] "
                   "[--quick] [--out=DIR] "
                   "[--markdown=FILE]\n";
      return 2;
    }
  }
  for (const auto& t : o.tasks)
    if (t != "audio" && t != "mavnet" && t != "depth") {
      std::cerr << "bench_train_loop: unknown task " << t << "\n";
      return 2;
    }
  const bool own_out = o.out.empty();
  if (own_out)
    o.out = fs::temp_directory_path() / ("fbd_bench_train_" + std::to_string(::getpid()));
  fs::create_directories(o.out);
  const int threads = fbd::set_num_threads(o.threads);
  fbd::log::set_level(fbd::log::Level::kWarn);  // train()'s per-epoch lines would drown the table
  torch::Device device(torch::kCPU);

  std::ostringstream table;
  table << "| task | batch | steps | samples/s loop | samples/s bare | overhead % | "
           "loss() metrics % | read+prepare s | loop s | loader wait s |\n"
        << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::ostringstream details;
  for (const std::string& task : o.tasks) {
    Setup s = setup_for(task, o);
    const fs::path dir = o.out / task;
    fs::create_directories(dir);
    const fs::path store_path = dir / "store.h5";
    fs::remove(store_path);
    const auto t_store = std::chrono::steady_clock::now();
    fbd::train::testing::write_tiny_store(store_path, s.store);
    const double store_s = seconds_since(t_store);
    s.config.data = store_path;
    s.config.device = "cpu";
    const fbd::train::TrainingStore store = fbd::train::TrainingStore::open(store_path);

    // Batches for the bare runs: epoch 0's, at most 32 of them held (cycled
    // for longer runs, so memory stays bounded).
    Measured m;
    std::vector<TensorMap> batches;
    int64_t steps_per_epoch = 0;
    {
      auto probe = fbd::train::make_task(s.config, store);
      m.data_s = prepare_batches(*probe, s.config, 0, 32, batches, steps_per_epoch);
      if (task == "mavnet")
        for (auto& b : batches) b["valid_rows"] = b.at("label").gt(0.5).nonzero().flatten();
    }
    const int64_t steps = steps_per_epoch * o.epochs;
    m.bare_samples = steps * o.batch;
    // Warm-up: the allocator's and the thread pool's first touches.
    run_bare(s.config, store, batches, std::min<int64_t>(steps, 2), false);
    for (int rep = 0; rep < o.reps; ++rep) {
      // Alternate (a) and (b) so load from other work on the machine hits both.
      run_loop(s.config, dir / ("run" + std::to_string(rep)), m);
      const double bare = run_bare(s.config, store, batches, steps, false);
      m.bare_rate.push_back(static_cast<double>(m.bare_samples) / bare);
      m.bare_s = std::min(m.bare_s, bare);
      m.metrics_s = std::min(m.metrics_s, run_bare(s.config, store, batches, steps, true));
    }
    const double loop_per = m.loop_s / m.loop_samples;
    const double bare_per = m.bare_s / static_cast<double>(m.bare_samples);
    const double overhead = loop_per / bare_per - 1;
    table << "| " << task << " | " << o.batch << " | " << steps << " | " << fixed(1 / loop_per, 1)
          << " | " << fixed(1 / bare_per, 1) << " | " << fixed(100 * overhead, 1) << " | "
          << fixed(100 * (m.metrics_s / m.bare_s - 1), 1) << " | " << fixed(m.data_s * o.epochs, 2)
          << " | " << fixed(m.loop_s, 2) << " | " << fixed(m.loader_wait_s, 3) << " |\n";
    details << "- " << task << ": store " << s.store.sequences << " sequences, crop "
            << s.store.crop << ", impact " << s.store.impact_samples << ", depth "
            << s.store.depth_samples << " samples (written in " << fixed(store_s, 1)
            << " s, not timed); " << store.sequences().size() << " sequences, " << steps_per_epoch
            << " steps/epoch; loop samples/s per rep";
    for (double r : m.loop_rate) details << " " << fixed(r, 1);
    details << ", bare";
    for (double r : m.bare_rate) details << " " << fixed(r, 1);
    details << "; train() wall " << fixed(m.train_wall_s, 2)
            << " s (with task setup, checkpoint and model files)\n";
    std::cerr << "bench_train_loop: " << task << " done\n";
  }

  std::ostringstream report;
  report << "Training loop vs bare math, CPU, " << threads << " thread(s), " << o.epochs
         << " epoch(s), best of " << o.reps << " alternating repetition(s)"
         << (o.quick ? ", quick sizes" : "") << "; LibTorch " << fbd::torch_version() << ".\n\n"
         << table.str() << "\n"
         << "overhead = loop time per sample / bare time per sample − 1 (loop: metrics.csv's "
            "per-epoch seconds, no validation; bare: forward, loss, backward, Adam on batches "
            "prepared once). loss() metrics: the task's loss() with its metric sums over the bare "
            "loss. read+prepare: the epochs' reads and prepare() on the main thread alone, the "
            "work the loader thread does beside the math.\n\n"
         << details.str();
  std::cout << report.str();
  if (!o.markdown.empty()) {
    if (o.markdown.has_parent_path()) fs::create_directories(o.markdown.parent_path());
    std::ofstream(o.markdown) << report.str();
  }
  if (own_out) fs::remove_all(o.out);
  return 0;
}
