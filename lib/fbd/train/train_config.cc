#include "fbd/train/train_config.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/train/task.h"

namespace fbd::train {

namespace {

void require(bool ok, const char* flag, const std::string& reason) {
  if (!ok) throw_input_error(flag, reason);
}

void add_fields(ConfigText& text, const TrainConfig& config, bool for_resume) {
  text.add("task", config.task);
  visit_train_fields([&](const char* name, auto member, const char*) {
    const std::string key = name;
    // Only how long, where and on how many processes to run may change.
    if (for_resume &&
        (key == "epochs" || key == "profile" || key == "device" || key == "out" ||
         key == "master" || key == "rank" || key == "world_size" || key == "prefetch_batches"))
      return;
    text.add(ConfigText::flag_name(name), config.*member);
  });
}

}  // namespace

TrainConfig train_profile(const std::string& name, const std::string& task) {
  TrainConfig c;
  c.profile = name;
  c.task = task;
  // The study fine-tuned Monodepth2 with Adam at 1e-4 (Monodepth2's own
  // batch is 12).
  if (parse_task(task) == Task::kMonodepth) {
    c.learning_rate = 1e-4;
    c.min_learning_rate = 1e-6;
    c.batch_size = 12;
    c.epochs = 20;
  }
  if (name == "study") return c;
  if (name != "quick") throw_input_error("--profile", "'" + name + "' is not study or quick");
  c.patience = 5;
  switch (parse_task(task)) {
    case Task::kAudio:  // cheap already: a ResNet-18 on a 64x14 spectrogram
      c.epochs = 20;
      break;
    case Task::kMavNet:  // 128-pixel crops cost ~5 GFLOP a pair; 64 and half the width, 1/16
      c.epochs = 4;
      c.mavnet_input_size = 64;
      c.down_channels = {8, 16, 32, 64, 128};
      c.samples_per_epoch = 1024;
      c.val_samples = 512;
      // A sequence's 40 pairs lie together: small blocks spread an epoch's
      // 1024 pairs over many sequences instead of a few.
      c.read_block_rows = 32;
      break;
    case Task::kMonodepth:  // ~2 GFLOP a 256x160 frame for a step; ~200 frames an epoch
      // On a quick store the validation loss moves little after epoch 3
      // (0.60 at 3, 0.58 at 8), and an epoch costs 20-35 s of the quickstart.
      c.epochs = 6;
      c.batch_size = 8;
      break;
    case Task::kDepth:  // the 2-D blocks over [64 x 1000] maps dominate
      c.epochs = 15;
      c.encoder_channels = 16;
      c.residual_channels = 16;
      c.stem_stride = 2;
      break;
  }
  return c;
}

void validate(const TrainConfig& config) {
  parse_task(config.task);
  require(!config.data.empty(), "--data", "is required");
  require(!config.out.empty(), "--out", "is required");
  require(config.epochs >= 1, "--epochs", "must be at least 1");
  require(config.batch_size >= 1, "--batch-size", "must be at least 1");
  require(config.learning_rate > 0 && std::isfinite(config.learning_rate), "--learning-rate",
          "must be positive");
  require(config.weight_decay >= 0, "--weight-decay", "must not be negative");
  require(config.val_share >= 0 && config.val_share < 1, "--val-share", "must be in [0, 1)");
  require(config.lr_patience >= 1, "--lr-patience", "must be at least 1");
  require(config.lr_factor > 0 && config.lr_factor <= 1, "--lr-factor", "must be in (0, 1]");
  require(config.min_learning_rate >= 0, "--min-learning-rate", "must not be negative");
  require(config.patience >= 0, "--patience", "must not be negative");
  require(config.samples_per_epoch >= 0, "--samples-per-epoch", "must not be negative");
  require(config.val_samples >= 0, "--val-samples", "must not be negative");
  require(config.device == "auto" || config.device == "cpu" || config.device == "cuda", "--device",
          "must be auto, cpu or cuda");
  require(config.read_block_rows >= 1, "--read-block-rows", "must be at least 1");
  require(config.shuffle_blocks >= 1, "--shuffle-blocks", "must be at least 1");
  require(config.prefetch_batches >= 1, "--prefetch-batches", "must be at least 1");
  require(config.world_size >= 1, "--world-size", "must be at least 1");
  require(config.rank >= 0 && config.rank < std::max(1, config.world_size), "--rank",
          "must be in [0, world size)");
  require(config.audio_embedding_dim >= 1, "--audio-embedding-dim", "must be at least 1");
  require(config.audio_base_width >= 1, "--audio-base-width", "must be at least 1");
  require(config.n_mels >= 1, "--n-mels", "must be at least 1");
  require(config.n_fft >= 2, "--n-fft", "must be at least 2");
  require(config.hop_samples >= 1, "--hop-samples", "must be at least 1");
  require(!config.down_channels.empty(), "--down-channels", "needs at least one block");
  for (int c : config.down_channels) require(c >= 1, "--down-channels", "must all be at least 1");
  require(config.mavnet_input_size >= 0, "--mavnet-input-size", "must not be negative");
  require(config.mask_loss == "bce" || config.mask_loss == "bce_dice", "--mask-loss",
          "must be bce or bce_dice");
  require(config.mask_loss_weight >= 0, "--mask-loss-weight", "must not be negative");
  require(config.input_samples >= 0, "--input-samples", "must not be negative");
  require(config.lead_samples >= -1, "--lead-samples", "must be -1 (the store's) or more");
  require(config.highlight_samples >= 1, "--highlight-samples", "must be at least 1");
  require(config.target == "direct" || config.target == "indirect", "--target",
          "must be direct or indirect");
  require(config.pooling == "mean" || config.pooling == "time", "--pooling",
          "must be mean or time");
  require(config.object_feature_dim >= 1, "--object-feature-dim", "must be at least 1");
  require(config.encoder_channels >= 1, "--encoder-channels", "must be at least 1");
  require(config.encoder_window_samples >= 1, "--encoder-window-samples", "must be at least 1");
  require(config.encoder_stride_samples >= 1, "--encoder-stride-samples", "must be at least 1");
  require(config.residual_channels >= 1, "--residual-channels", "must be at least 1");
  require(config.stem_stride >= 1, "--stem-stride", "must be at least 1");
  require(config.residual_blocks >= 0, "--residual-blocks", "must not be negative");
  require(config.temperature_c > -60 && config.temperature_c < 60, "--temperature-c",
          "must be an air temperature in (-60, 60) °C");
  require(config.map_loss == "silog" || config.map_loss == "l1", "--map-loss",
          "must be silog or l1");
  require(config.silog_lambda >= 0 && config.silog_lambda <= 1, "--silog-lambda",
          "must be in [0, 1]");
  require(config.smoothness_weight >= 0, "--smoothness-weight", "must not be negative");
  require(config.monodepth_scales >= 1 && config.monodepth_scales <= 4, "--monodepth-scales",
          "must be 1 to 4");
  require(config.min_depth_m > 0 && config.max_depth_m > config.min_depth_m, "--min-depth-m",
          "needs 0 < --min-depth-m < --max-depth-m");
  require(config.augment_shift_samples >= 0, "--augment-shift-samples", "must not be negative");
  require(config.augment_gain_db >= 0, "--augment-gain-db", "must not be negative");
  require(config.augment_noise_snr_db >= 0, "--augment-noise-snr-db", "must not be negative");
}

std::string to_config_text(const TrainConfig& config) {
  ConfigText text;
  text.comment("fbd-train settings of this run (fbd-train --config reads it back)");
  add_fields(text, config, false);
  return text.str();
}

std::string resume_fingerprint(const TrainConfig& config) {
  ConfigText text;
  add_fields(text, config, true);
  return text.str();
}

}  // namespace fbd::train
