#include "fbd/train/trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/progress.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/core/threads.h"
#include "fbd/io/versions.h"
#include "fbd/train/batch_loader.h"
#include "fbd/train/checkpoint.h"
#include "fbd/train/distributed.h"
#include "fbd/train/epoch_plan.h"
#include "fbd/train/model_file.h"
#include "fbd/train/stop_signal.h"
#include "fbd/train/train_task.h"
#include "fbd/train/training_store.h"

namespace fbd::train {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

torch::Device pick_device(const std::string& name) {
  const bool cuda = torch::cuda::is_available();
  if (name == "cuda" && !cuda)
    throw_input_error("--device", "cuda asked for, but this LibTorch has no CUDA device");
  return (name == "cuda" || (name == "auto" && cuda)) ? torch::Device(torch::kCUDA)
                                                      : torch::Device(torch::kCPU);
}

TensorMap to_device(TensorMap batch, const torch::Device& device) {
  if (device.is_cpu()) return batch;
  for (auto& [name, t] : batch) t = t.to(device, /*non_blocking=*/true);
  return batch;
}

// Recordings held out for validation: a seeded hash per recording, so adding
// recordings never moves the others; at least one on each side when there
// are two or more.
std::set<std::string> carve_validation(const std::vector<std::string>& recordings, double share,
                                       uint64_t seed) {
  std::set<std::string> all(recordings.begin(), recordings.end()), val;
  if (share <= 0 || all.size() < 2) return val;
  std::string lowest;
  double lowest_u = 2;
  for (const auto& r : all) {
    const double u = static_cast<double>(hash_text(r, mix_seed(seed, 0x7a1)) >> 11) * 0x1.0p-53;
    if (u < share) val.insert(r);
    if (u < lowest_u) lowest_u = u, lowest = r;
  }
  if (val.empty()) val.insert(lowest);
  if (val.size() == all.size()) val.erase(val.begin());
  return val;
}

std::string format_value(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream out;
  out << std::setprecision(6) << v;
  return out.str();
}

void write_metrics_csv(const fs::path& path, const TrainState& s) {
  std::ostringstream out;
  for (size_t i = 0; i < s.columns.size(); ++i) out << (i ? "," : "") << s.columns[i];
  out << "\n";
  for (const auto& row : s.metrics) {
    for (size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << format_value(row[i]);
    out << "\n";
  }
  write_text_file_atomic(path, out.str());
}

void set_learning_rate(torch::optim::Adam& optimizer, double lr) {
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

}  // namespace

TrainResult train(const TrainConfig& given) {
  TrainConfig config = given;
  validate(config);
  const Task task_kind = parse_task(config.task);
  DistributedOptions dist_options;
  dist_options.world_size = config.world_size;
  dist_options.rank = config.rank;
  dist_options.master = config.master;
  dist_options = distributed_from_environment(dist_options);
  config.world_size = dist_options.world_size;
  config.rank = dist_options.rank;
  const TrainingStore store = TrainingStore::open(config.data);
  std::unique_ptr<TrainTask> task = make_task(config, store);
  const torch::Device device = pick_device(config.device);
  const std::shared_ptr<torch::nn::Module> net = task->module();
  net->to(device);

  // Rows of the training split, cut into training and validation by recording.
  const auto& recordings = task->row_recordings();
  const std::set<std::string> val_recordings =
      carve_validation(recordings, config.val_share, config.seed);
  std::vector<int64_t> train_rows, val_rows;
  for (size_t i = 0; i < recordings.size(); ++i)
    (val_recordings.count(recordings[i]) ? val_rows : train_rows)
        .push_back(static_cast<int64_t>(i));
  if (config.val_samples > 0 && static_cast<int64_t>(val_rows.size()) > config.val_samples) {
    SeededDraw draw(mix_seed(config.seed, 0x7a15));
    draw.shuffle(val_rows);
    val_rows.resize(static_cast<size_t>(config.val_samples));
    std::sort(val_rows.begin(), val_rows.end());
  }
  const int64_t global_batch = config.batch_size;
  if (static_cast<int64_t>(train_rows.size()) < global_batch)
    throw_input_error(store.path().string(),
                      "has " + std::to_string(train_rows.size()) + " training rows for the " +
                          config.task + " task, fewer than one batch of " +
                          std::to_string(global_batch) + " (lower --batch-size or --val-share)");

  Distributed dist(dist_options);
  const bool main_rank = dist.is_main();
  torch::optim::Adam optimizer(
      net->parameters(),
      torch::optim::AdamOptions(config.learning_rate).weight_decay(config.weight_decay));

  fs::create_directories(config.out);
  const fs::path checkpoint = checkpoint_path(config.out);
  TrainState state;
  // A rerun resumes only the same settings on the same store.
  const std::string fingerprint =
      resume_fingerprint(config) + "store = " + store.provenance().fingerprint + "\n";
  if (fs::exists(checkpoint)) {
    state = load_checkpoint(checkpoint, *net, optimizer);
    if (state.fingerprint != fingerprint)
      throw_input_error(
          config.out.string(),
          "holds a run with other settings or of another store (only --epochs, --device and "
          "the process placement may change on a rerun); use another --out or remove "
          "checkpoint.pt");
    net->to(device);
    log::info("train: resuming ", config.out.string(), " after epoch ", state.epochs_done,
              state.batches_done ? " and " + std::to_string(state.batches_done) + " batches" : "");
  } else {
    state.fingerprint = fingerprint;
    state.learning_rate = config.learning_rate;
    state.columns = {"epoch", "learning_rate", "seconds", "val_seconds", "train_samples"};
    for (const auto& m : task->metric_names()) state.columns.push_back("train_" + m);
    for (const auto& m : task->metric_names()) state.columns.push_back("val_" + m);
  }
  dist.broadcast_parameters(*net);
  set_learning_rate(optimizer, state.learning_rate);
  if (main_rank) write_text_file_atomic(config.out / "config.toml", to_config_text(config));

  // What the model file says it saw.
  ModelInfo info;
  info.task = task_kind;
  info.options_json = task->model_options_json();
  info.config_text = to_config_text(config);
  info.store = store.provenance();
  info.tool = io::version_line();
  {
    std::set<std::string> train_clips, val_clips;
    for (int64_t r : train_rows) train_clips.insert(recordings[static_cast<size_t>(r)]);
    val_clips.insert(val_recordings.begin(), val_recordings.end());
    for (const auto& q : store.sequences()) {
      if (q.split != "train") continue;
      if (train_clips.count(q.clip_id)) info.train_sequences.push_back(q.id);
      if (val_clips.count(q.clip_id)) info.val_sequences.push_back(q.id);
    }
  }
  log::info("train: ", config.task, " on ", store.path().string(), ": ", train_rows.size(),
            " training rows, ", val_rows.size(), " validation rows from ", val_recordings.size(),
            " recording(s); ",
            device.is_cpu() ? "CPU, " + std::to_string(num_threads()) + " thread(s)" : "CUDA",
            dist.world_size() > 1 ? ", rank " + std::to_string(dist.rank()) + " of " +
                                        std::to_string(dist.world_size())
                                  : "");

  TrainResult result;
  // A run that ended with its epochs goes on when asked for more; one that
  // stopped early stays stopped.
  if (state.finished && state.finish_reason.rfind("all ", 0) == 0 &&
      state.epochs_done < config.epochs)
    state.finished = false;
  if (state.finished)
    log::info("train: ", config.out.string(), " is complete (", state.finish_reason, ")");

  StopSignal stop;
  const BatchLoader::ReadRows read = [&](int64_t first, int64_t end) {
    return task->read_rows(first, end);
  };
  auto evaluate = [&](MetricSums& sums) {
    if (val_rows.empty()) return;
    torch::NoGradGuard no_grad;
    net->eval();
    PlanOptions p;
    p.batch_size = global_batch;
    p.block_rows = config.read_block_rows;
    p.shuffle = false;
    p.drop_last = false;
    BatchLoader loader(
        plan_epoch(val_rows, p, 0), read,
        [&](TensorMap rows, uint64_t seed) { return task->prepare(std::move(rows), seed, false); },
        0, config.prefetch_batches);
    while (auto batch = loader.next())
      task->loss(to_device(std::move(batch->second), device), sums);
  };

  // An epoch's loader; the next one starts while this epoch validates, so
  // its first buffer is read by the time its first step needs it.
  struct EpochLoader {
    int epoch = 0;
    int64_t batches = 0;
    std::unique_ptr<BatchLoader> loader;
  };
  auto start_epoch = [&](int epoch, int64_t skip) {
    PlanOptions p;
    p.batch_size = global_batch;
    p.block_rows = config.read_block_rows;
    p.shuffle_blocks = config.shuffle_blocks;
    p.max_rows = config.samples_per_epoch;
    p.world_size = dist.world_size();
    p.rank = dist.rank();
    p.seed = config.seed;
    auto e = std::make_unique<EpochLoader>();
    e->epoch = epoch;
    std::vector<PlannedBuffer> plan = plan_epoch(train_rows, p, epoch);
    e->batches = batch_count(plan);
    e->loader = std::make_unique<BatchLoader>(
        std::move(plan), read,
        [&](TensorMap rows, uint64_t seed) { return task->prepare(std::move(rows), seed, true); },
        skip, config.prefetch_batches);
    return e;
  };
  std::unique_ptr<EpochLoader> next;

  while (!state.finished && state.epochs_done < config.epochs) {
    const int epoch = state.epochs_done;  // 0-based
    const auto t0 = std::chrono::steady_clock::now();
    MetricSums train_sums = state.partial;
    // The loader started during the last epoch's validation, or a new one.
    std::unique_ptr<EpochLoader> current = std::move(next);
    if (!current || current->epoch != epoch) current = start_epoch(epoch, state.batches_done);
    const int64_t batches = current->batches;
    BatchLoader& loader = *current->loader;
    Progress progress("epoch " + std::to_string(epoch + 1) + "/" + std::to_string(config.epochs),
                      batches, "batches");
    progress.advance(state.batches_done);
    net->train();
    bool stopped = false;
    while (auto batch = loader.next()) {
      TensorMap b = to_device(std::move(batch->second), device);
      optimizer.zero_grad();
      const at::Tensor loss = task->loss(b, train_sums);
      if (!std::isfinite(loss.item<double>()))
        throw_internal_error(config.out.string(),
                             "the loss became " + format_value(loss.item<double>()) + " in epoch " +
                                 std::to_string(epoch + 1) + " (lower --learning-rate)");
      loss.backward();
      dist.average_gradients(*net);
      optimizer.step();
      state.batches_done = batch->first + 1;
      progress.advance();
      // Every rank stops at the same step.
      bool stop_now = stop.requested();
      if (dist.world_size() > 1) stop_now = dist.sum({stop_now ? 1.0 : 0.0}).at(0) > 0;
      if (stop_now) {
        stopped = true;
        break;
      }
    }
    result.loader_wait_s += loader.wait_s();
    if (stopped) {
      state.partial = train_sums;
      state.partial_seconds += seconds_since(t0);
      if (main_rank) save_checkpoint(checkpoint, *net, optimizer, state);
      log::warn("train: stopped by signal ", stop.signal(), " in epoch ", epoch + 1,
                " after batch ", state.batches_done,
                "; checkpoint written, rerun the same command to resume");
      result.interrupted = true;
      result.epochs_done = state.epochs_done;
      return result;
    }
    progress.finish();
    // Training sums of all ranks together.
    if (dist.world_size() > 1) {
      std::vector<std::string> keys;
      std::vector<double> values;
      for (const auto& [k, v] : train_sums.sums) keys.push_back(k), values.push_back(v);
      values = dist.sum(values);
      for (size_t i = 0; i < keys.size(); ++i) train_sums.sums[keys[i]] = values[i];
    }
    const double train_seconds = state.partial_seconds + seconds_since(t0);
    current.reset();
    if (epoch + 1 < config.epochs) next = start_epoch(epoch + 1, 0);
    const auto v0 = std::chrono::steady_clock::now();
    MetricSums val_sums;
    evaluate(val_sums);
    const double val_seconds = seconds_since(v0);
    const std::vector<double> train_metrics = task->metrics(train_sums);
    const std::vector<double> val_metrics =
        val_rows.empty() ? std::vector<double>(train_metrics.size(), std::nan(""))
                         : task->metrics(val_sums);
    std::vector<double> row{static_cast<double>(epoch + 1), state.learning_rate, train_seconds,
                            val_seconds, train_sums.get("rows")};
    row.insert(row.end(), train_metrics.begin(), train_metrics.end());
    row.insert(row.end(), val_metrics.begin(), val_metrics.end());
    state.metrics.push_back(row);
    state.epochs_done = epoch + 1;
    state.batches_done = 0;
    state.partial = {};
    state.partial_seconds = 0;

    // The schedule watches the validation loss (the training loss without validation).
    const double watched = val_rows.empty() ? train_metrics.at(0) : val_metrics.at(0);
    const bool better = watched < state.best_loss;
    if (better) {
      state.best_loss = watched;
      state.best_epoch = epoch + 1;
      state.epochs_since_best = 0;
      state.epochs_since_drop = 0;
      info.epoch = epoch + 1;
      info.val_loss = val_rows.empty() ? std::nan("") : watched;
      if (main_rank) save_model(model_path(config.out), *net, info);
    } else {
      ++state.epochs_since_best;
      if (++state.epochs_since_drop >= config.lr_patience &&
          state.learning_rate > config.min_learning_rate) {
        state.learning_rate =
            std::max(config.min_learning_rate, state.learning_rate * config.lr_factor);
        state.epochs_since_drop = 0;
        set_learning_rate(optimizer, state.learning_rate);
        log::info("train: learning rate lowered to ", state.learning_rate);
      }
    }
    log::info("train: epoch ", epoch + 1, "/", config.epochs, ": train loss ",
              format_value(train_metrics.at(0)),
              val_rows.empty() ? std::string() : ", val loss " + format_value(val_metrics.at(0)),
              better ? " (best)" : "", ", ", format_value(train_seconds + val_seconds), " s");
    if (config.patience > 0 && state.epochs_since_best >= config.patience) {
      state.finished = true;
      state.finish_reason =
          "early stop: no better validation loss in " + std::to_string(config.patience) + " epochs";
    } else if (state.epochs_done >= config.epochs) {
      state.finished = true;
      state.finish_reason = "all " + std::to_string(config.epochs) + " epochs";
    }
    if (main_rank) {
      save_checkpoint(checkpoint, *net, optimizer, state);
      write_metrics_csv(metrics_path(config.out), state);
    }
    if (state.finished) break;
  }
  dist.barrier();
  result.epochs_done = state.epochs_done;
  result.best_epoch = state.best_epoch;
  result.best_loss = state.best_loss;
  result.finish_reason = state.finish_reason;
  result.model = model_path(config.out);
  if (main_rank)
    log::info("train: done (", state.finish_reason, "); best epoch ", state.best_epoch, ", loss ",
              format_value(state.best_loss), "; model ", result.model.string());
  return result;
}

}  // namespace fbd::train
