#pragma once
// Everything fbd-train can be told. Every field is a command-line flag and a
// config key of the same name (dashes for underscores); configs/fbd-train.toml
// documents them. Keys of another task are accepted and ignored, so one file
// can hold the settings of all three.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fbd::train {

struct TrainConfig {
  std::string task;  // audio, mavnet, depth or monodepth (the positional argument)
  // study: the study's network sizes and 30 epochs; quick: networks and
  // epochs sized for a 2-core machine (train_profile() says which).
  std::string profile = "study";
  std::filesystem::path data;  // store.h5, or the folder holding it
  std::filesystem::path out;   // the run folder

  // Optimisation: Adam with the study's learning rate and batch.
  int epochs = 30;
  int batch_size = 32;
  double learning_rate = 1e-3;
  double weight_decay = 0;
  uint64_t seed = 1;
  // Validation: this share of the training split's recordings (never test).
  double val_share = 0.15;
  // Learning rate × lr_factor after lr_patience epochs without a better
  // validation loss, down to min_learning_rate; stop after `patience` such
  // epochs (0: never stop early).
  int lr_patience = 3;
  double lr_factor = 0.5;
  double min_learning_rate = 1e-5;
  int patience = 8;
  // Training rows per epoch: 0 takes every row once; fewer gives a seeded
  // subset, new each epoch (quick runs on 2 cores).
  int samples_per_epoch = 0;
  // Validation rows per epoch: 0 takes all; fewer gives one seeded subset,
  // the same every epoch so that epochs compare.
  int val_samples = 0;
  std::string device = "auto";  // auto (CUDA when available), cpu or cuda

  // The loader: rows read in blocks, shuffled within a few blocks at a time
  // (HDF5 reads whole compressed chunks, so a global shuffle would decompress
  // every chunk once per row), prepared ahead on a thread.
  int read_block_rows = 256;
  int shuffle_blocks = 4;
  int prefetch_batches = 4;

  // Data-parallel training over c10d/Gloo. Left at these defaults, they come
  // from WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT (or Slurm's
  // SLURM_NTASKS and SLURM_PROCID) when those are set.
  int world_size = 1;
  int rank = 0;
  std::string master;  // host:port of rank 0

  // Audio encoder (task audio, and inside MAVNet).
  int audio_embedding_dim = 256;
  int audio_base_width = 64;  // ResNet-18: 64
  int n_mels = 64;
  int n_fft = 1024;
  int hop_samples = 240;
  bool object_head = false;  // also classify the object, not only its material

  // MAVNet.
  std::vector<int> down_channels = {16, 32, 64, 128, 256};
  // The crop is resized to this many pixels a side before the network (0:
  // the store's crop, 128 by default). MAVNet's cost grows with its square:
  // a 128-pixel crop costs about 5 GFLOP a pair for a training step.
  int mavnet_input_size = 0;
  std::filesystem::path audio_model;  // an audio run's model.pt to start the encoder from
  double mask_loss_weight = 1.0;
  // bce: the study's per-pixel BCE; bce_dice: plus a soft Dice term, which
  // small objects need (docs/training.md).
  std::string mask_loss = "bce";
  bool augment_flip = true;  // mirror crops left-right (the flow's x flips with them)

  // Depth regressor.
  // 0: enough for the farthest training distance (+15 %) and the shifts, at
  // most the store's clip; a sound farther than that is not in the input.
  int input_samples = 0;
  int lead_samples = -1;  // audio before the video contact time; -1: as the store cut it
  bool highlight = true;  // false: the study's ablation without the highlight channel
  int highlight_samples = 24;
  std::string target = "direct";  // direct (metres) or indirect (the onset's time)
  bool object_features = false;   // an embedding of the object's crop joins the regressor
  int object_feature_dim = 32;
  int encoder_channels = 64;
  int encoder_window_samples = 16;
  int encoder_stride_samples = 8;
  int residual_channels = 32;
  int residual_blocks = 4;
  int stem_stride = 1;
  // mean: the study's global pooling (delays within the blocks' reach, a few
  // metres); time: keep the time axis into the last layer (any delay the
  // clip holds).
  std::string pooling = "time";
  double temperature_c = 20;  // speed of sound for the indirect target and the no-highlight variant

  // Monodepth2 (task monodepth): fine-tuned on the store's sparse LiDAR
  // depth maps, on the valid pixels only.
  std::filesystem::path init;  // weights from scripts/convert_monodepth2.py; empty: from scratch
  std::string map_loss = "silog";   // silog (scale-invariant log) or l1 (metres)
  double silog_lambda = 0.85;       // 1: fully scale-invariant; 0: plain log-depth error
  double smoothness_weight = 1e-3;  // edge-aware disparity smoothness, halved per scale
  int monodepth_scales = 4;         // disparity scales the loss sees (1 … 4)
  double min_depth_m = 0.1;         // the disparity's range
  double max_depth_m = 100;
  bool augment_color = true;  // brightness, contrast and saturation jitter of ±20 %

  // Augmentation (training rows only).
  int augment_shift_samples = 240;  // the clip's start moves; the highlight moves with it
  double augment_gain_db = 6;       // uniform in ±this
  double augment_noise_snr_db =
      0;  // > 0: white noise this far below the clip's power, half the rows
};

template <typename Visitor>
void visit_train_fields(Visitor&& v) {
  v("profile", &TrainConfig::profile, "study (the study's sizes) or quick (sized for 2 CPU cores)");
  v("data", &TrainConfig::data, "The store (store.h5 or the folder holding it)");
  v("out", &TrainConfig::out, "Run folder (model.pt, metrics.csv, checkpoint.pt, config.toml)");
  v("epochs", &TrainConfig::epochs, "Epochs to train (a rerun with more continues)");
  v("batch_size", &TrainConfig::batch_size, "Global batch size");
  v("learning_rate", &TrainConfig::learning_rate, "Adam learning rate");
  v("weight_decay", &TrainConfig::weight_decay, "Adam weight decay");
  v("seed", &TrainConfig::seed,
    "Seed for initialisation, validation recordings, order and augmentation");
  v("val_share", &TrainConfig::val_share, "Share of training recordings held out for validation");
  v("lr_patience", &TrainConfig::lr_patience,
    "Epochs without a better validation loss before the rate drops");
  v("lr_factor", &TrainConfig::lr_factor, "Factor of each drop of the learning rate");
  v("min_learning_rate", &TrainConfig::min_learning_rate, "Lowest learning rate");
  v("patience", &TrainConfig::patience,
    "Stop after this many epochs without improvement (0: never)");
  v("samples_per_epoch", &TrainConfig::samples_per_epoch, "Training rows per epoch (0: all)");
  v("val_samples", &TrainConfig::val_samples,
    "Validation rows per epoch (0: all; else one fixed subset)");
  v("device", &TrainConfig::device, "auto, cpu or cuda");
  v("read_block_rows", &TrainConfig::read_block_rows, "Rows per read from the store");
  v("shuffle_blocks", &TrainConfig::shuffle_blocks, "Blocks shuffled together");
  v("prefetch_batches", &TrainConfig::prefetch_batches, "Batches prepared ahead of the math");
  v("world_size", &TrainConfig::world_size,
    "Processes in data-parallel training (1: WORLD_SIZE if set)");
  v("rank", &TrainConfig::rank, "This process's rank (0: RANK if set)");
  v("master", &TrainConfig::master, "host:port of rank 0 (empty: MASTER_ADDR:MASTER_PORT)");
  v("audio_embedding_dim", &TrainConfig::audio_embedding_dim, "Audio embedding size");
  v("audio_base_width", &TrainConfig::audio_base_width,
    "ResNet-18 stem width of the audio encoder");
  v("n_mels", &TrainConfig::n_mels, "Mel bands of the audio encoder's spectrogram");
  v("n_fft", &TrainConfig::n_fft, "FFT size of the spectrogram");
  v("hop_samples", &TrainConfig::hop_samples, "Hop of the spectrogram");
  v("object_head", &TrainConfig::object_head, "Audio task: also classify the object");
  v("down_channels", &TrainConfig::down_channels, "MAVNet down blocks (the up path mirrors them)");
  v("mavnet_input_size", &TrainConfig::mavnet_input_size,
    "MAVNet: crop side fed to the network (0: the store's)");
  v("audio_model", &TrainConfig::audio_model,
    "MAVNet: start the audio encoder from this audio model");
  v("mask_loss_weight", &TrainConfig::mask_loss_weight, "MAVNet: weight of the mask loss");
  v("mask_loss", &TrainConfig::mask_loss, "MAVNet: bce (the study's) or bce_dice (plus soft Dice)");
  v("augment_flip", &TrainConfig::augment_flip, "MAVNet: mirror crops left-right at random");
  v("input_samples", &TrainConfig::input_samples,
    "Depth: input length (0: the farthest training distance's)");
  v("lead_samples", &TrainConfig::lead_samples,
    "Depth: audio before the video time (-1: the store's)");
  v("highlight", &TrainConfig::highlight, "Depth: mark the video time in a second channel");
  v("highlight_samples", &TrainConfig::highlight_samples, "Depth: width of the highlight");
  v("target", &TrainConfig::target, "Depth: direct (metres) or indirect (the onset's time)");
  v("object_features", &TrainConfig::object_features,
    "Depth: join an embedding of the object's crop");
  v("object_feature_dim", &TrainConfig::object_feature_dim, "Depth: size of that embedding");
  v("encoder_channels", &TrainConfig::encoder_channels, "Depth: channels of the 1-D encoder");
  v("encoder_window_samples", &TrainConfig::encoder_window_samples, "Depth: 1-D encoder window");
  v("encoder_stride_samples", &TrainConfig::encoder_stride_samples, "Depth: 1-D encoder stride");
  v("residual_channels", &TrainConfig::residual_channels,
    "Depth: width of the first residual block");
  v("residual_blocks", &TrainConfig::residual_blocks, "Depth: residual blocks");
  v("stem_stride", &TrainConfig::stem_stride,
    "Depth: stride of the 2-D stem (2: four times cheaper blocks)");
  v("pooling", &TrainConfig::pooling, "Depth: mean (global) or time (keep the time axis)");
  v("temperature_c", &TrainConfig::temperature_c, "Depth: air temperature for the speed of sound");
  v("init", &TrainConfig::init,
    "Monodepth: start from weights made by scripts/convert_monodepth2.py (empty: scratch)");
  v("map_loss", &TrainConfig::map_loss, "Monodepth: silog (scale-invariant log) or l1 (metres)");
  v("silog_lambda", &TrainConfig::silog_lambda, "Monodepth: variance weight of the silog loss");
  v("smoothness_weight", &TrainConfig::smoothness_weight,
    "Monodepth: edge-aware smoothness weight (halved per scale)");
  v("monodepth_scales", &TrainConfig::monodepth_scales, "Monodepth: disparity scales in the loss");
  v("min_depth_m", &TrainConfig::min_depth_m, "Monodepth: nearest depth the network can say");
  v("max_depth_m", &TrainConfig::max_depth_m, "Monodepth: farthest depth the network can say");
  v("augment_color", &TrainConfig::augment_color,
    "Monodepth: jitter brightness, contrast and saturation");
  v("augment_shift_samples", &TrainConfig::augment_shift_samples,
    "Random shift of the clip's start");
  v("augment_gain_db", &TrainConfig::augment_gain_db, "Random gain in ± dB");
  v("augment_noise_snr_db", &TrainConfig::augment_noise_snr_db,
    "White noise this far below the clip (0: off)");
}

// The defaults of a profile for a task: "study" is TrainConfig{}; "quick"
// shrinks the networks and epochs so that all three tasks train on the quick
// store in minutes on 2 cores. Throws fbd::Error (input, --profile) for
// another name.
TrainConfig train_profile(const std::string& name, const std::string& task);

// Rejects out-of-range settings before any work starts (fbd::Error, input,
// naming the flag).
void validate(const TrainConfig& config);

// The settings as a config file (config.toml in the run folder).
std::string to_config_text(const TrainConfig& config);

// What a rerun must share with the run it resumes: every key but the ones
// that only say how long or where to run (epochs, device, threads).
std::string resume_fingerprint(const TrainConfig& config);

}  // namespace fbd::train
