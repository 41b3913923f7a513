// Task `mavnet`: audio-visual correspondence on /pairs/train and
// /multi/train. The label says whether the frame belongs to the impact sound;
// the mask, learned on valid pairs only, is the object that made it.
#include <torch/torch.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/train/audio_windows.h"
#include "fbd/train/model_file.h"
#include "fbd/train/model_options.h"
#include "fbd/train/pair_tensor.h"
#include "fbd/train/tasks.h"

namespace fbd::train {

namespace {

namespace schema = dataset::schema;
namespace F = torch::nn::functional;

// Which kind of pair set a row comes from, for the metrics' split.
enum PairSet : int64_t { kSingle = 0, kMultiSimilar = 1, kMultiDifferent = 2 };

class MavNetTask : public TrainTask {
 public:
  MavNetTask(const TrainConfig& config, const TrainingStore& store) : store_(store) {
    store.require_group("/pairs", "mavnet");
    singles_ = schema::pairs("train");
    multi_ = schema::multi("train");
    if (!store.h5().exists(singles_ + "/" + schema::kLabel))
      throw_input_error(store.path().string(), "has no training pairs (" + singles_ + ")");
    const auto ids = [&](const std::string& g, const char* name) {
      return read_rows_tensor<int32_t>(store, g + "/" + name, 0,
                                       store.h5().dims(g + "/" + name).at(0))
          .to(torch::kLong);
    };
    single_sequence_ = to_vector(ids(singles_, schema::kSequence));
    single_frame_ = to_vector(ids(singles_, schema::kFrame));
    n_single_ = static_cast<int64_t>(single_sequence_.size());
    has_multi_ = store.h5().exists(multi_ + "/" + schema::kLabel) &&
                 store.h5().dims(multi_ + "/" + schema::kLabel).at(0) > 0;
    at::Tensor multi_sequence;
    if (has_multi_) {
      multi_sequence = ids(multi_, schema::kSequence);
      const at::Tensor similar = ids(multi_, "seq_similar");
      const at::Tensor multi_of_row = ids(multi_, schema::kMultiSequence);
      multi_set_ = torch::where(similar.index_select(0, multi_of_row).gt(0), int64_t{kMultiSimilar},
                                int64_t{kMultiDifferent});
      n_multi_ = multi_sequence.size(0);
    }
    const auto& seqs = store.sequences();
    auto recording = [&](int64_t s) -> const std::string& {
      if (s < 0 || s >= static_cast<int64_t>(seqs.size()))
        throw_input_error(store.path().string(),
                          "a pair refers to sequence " + std::to_string(s) + ", beyond the index");
      return seqs[static_cast<size_t>(s)].clip_id;
    };
    for (int64_t s : single_sequence_) recordings_.push_back(recording(s));
    for (int64_t s : to_vector(multi_sequence)) recordings_.push_back(recording(s));

    augmentation_ = {0, config.augment_gain_db, config.augment_noise_snr_db};
    flip_ = config.augment_flip;
    mask_weight_ = config.mask_loss_weight;
    mask_dice_ = config.mask_loss == "bce_dice";
    options_ = mavnet_options(config, store.audio_rate_hz());
    // The pretrained encoder's own sizes win over the config's; it may hold
    // an object head the embedding does not use.
    models::AudioEncoder pretrained{nullptr};
    if (!config.audio_model.empty()) {
      const ModelInfo info = read_model_info(config.audio_model);
      if (info.task != Task::kAudio)
        throw_input_error(config.audio_model.string(), "is a model of the " + to_string(info.task) +
                                                           " task, not audio (--audio-model)");
      pretrained = models::AudioEncoder(audio_encoder_options_from_json(
          nlohmann::json::parse(info.options_json).at("encoder").dump()));
      load_model_weights(config.audio_model, *pretrained, Task::kAudio);
      options_.audio = pretrained->options();
      options_.audio.object_classes = 0;  // MAVNet uses the embedding only
    }
    net_ = models::MavNet(options_);
    if (pretrained) {
      // Copy the shared weights into MAVNet's encoder.
      torch::NoGradGuard no_grad;
      auto source = pretrained->named_parameters(true);
      auto source_buffers = pretrained->named_buffers(true);
      for (auto& p : net_->audio_encoder()->named_parameters(true))
        p.value().copy_(source[p.key()]);
      for (auto& b : net_->audio_encoder()->named_buffers(true))
        b.value().copy_(source_buffers[b.key()]);
      log::info("mavnet: audio encoder starts from ", config.audio_model.string());
    }
    const int64_t crop = store.h5().dims(singles_ + "/" + schema::kMask).at(1);
    input_size_ = config.mavnet_input_size > 0 ? config.mavnet_input_size : crop;
    if (input_size_ % net_->size_multiple() != 0)
      throw_input_error(
          config.mavnet_input_size > 0 ? "--mavnet-input-size" : store.path().string(),
          "crops of " + std::to_string(input_size_) + " px are not a multiple of " +
              std::to_string(net_->size_multiple()) +
              " (use --mavnet-input-size 64 or 128, or fewer --down-channels)");
  }

  Task task() const override { return Task::kMavNet; }
  std::shared_ptr<torch::nn::Module> module() override { return net_.ptr(); }
  const std::vector<std::string>& row_recordings() const override { return recordings_; }

  TensorMap read_rows(int64_t first, int64_t end) const override {
    std::vector<TensorMap> parts;
    if (first < n_single_) parts.push_back(read_singles(first, std::min(end, n_single_)));
    if (end > n_single_)
      parts.push_back(read_multi(std::max<int64_t>(0, first - n_single_), end - n_single_));
    if (parts.size() == 1) return parts.front();
    TensorMap out;
    for (const auto& [name, t] : parts[0]) out[name] = torch::cat({t, parts[1].at(name)}, 0);
    return out;
  }

  TensorMap prepare(TensorMap rows, uint64_t seed, bool augment) const override {
    TensorMap out;
    at::Tensor rgbf =
        resize_rgbf(rgbf_batch(rows.at("rgb"), dequantise_flow(rows.at("flow"))), input_size_);
    at::Tensor mask = resize_mask(rows.at("mask").to(torch::kFloat).unsqueeze(1), input_size_);
    at::Tensor audio = rows.at("audio");
    if (augment) {
      if (flip_) {
        // Mirrored crops: the image and mask flip, and the flow's x with them.
        SeededDraw draw(mix_seed(seed, 4));
        std::vector<int64_t> flipped;
        for (int64_t i = 0; i < rgbf.size(0); ++i)
          if (draw.chance(0.5)) flipped.push_back(i);
        if (!flipped.empty()) {
          const at::Tensor idx = torch::tensor(flipped, torch::kLong);
          at::Tensor f = rgbf.index_select(0, idx).flip({3});
          f.select(1, 3).neg_();
          rgbf.index_copy_(0, idx, f);
          mask.index_copy_(0, idx, mask.index_select(0, idx).flip({3}));
        }
      }
      audio = apply_gain_and_noise(audio, augmentation_, seed);
    }
    out["rgbf"] = rgbf;
    out["mask"] = mask;
    out["audio"] = audio;
    out["label"] = rows.at("label").to(torch::kFloat);
    out["kind"] = rows.at("kind").to(torch::kLong);
    out["set"] = rows.at("set");
    return out;
  }

  at::Tensor loss(const TensorMap& batch, MetricSums& sums) override {
    const auto out = net_->forward(batch.at("rgbf"), batch.at("audio"));
    const at::Tensor& label = batch.at("label");
    const at::Tensor label_loss = F::binary_cross_entropy_with_logits(out.label_logit, label);
    // The mask is learned where the frame really sounds.
    const at::Tensor valid = label.gt(0.5);
    const int64_t n_valid = valid.sum().item<int64_t>();
    at::Tensor mask_loss = torch::zeros({}, label.options());
    if (n_valid > 0) {
      const at::Tensor logits = out.mask_logits.index({valid}),
                       truth = batch.at("mask").index({valid});
      mask_loss = F::binary_cross_entropy_with_logits(logits, truth);
      if (mask_dice_) {
        // Objects cover a few percent of the crop: per-pixel BCE alone is
        // content with an empty mask; the soft Dice term is not.
        const at::Tensor p = torch::sigmoid(logits).flatten(1), t = truth.flatten(1);
        const at::Tensor dice = (2 * (p * t).sum(1) + 1) / (p.sum(1) + t.sum(1) + 1);
        mask_loss = mask_loss + (1 - dice).mean();
      }
    }
    const at::Tensor loss = label_loss + mask_weight_ * mask_loss;

    torch::NoGradGuard no_grad;
    const double n = static_cast<double>(label.size(0));
    sums.add("rows", n);
    sums.add("loss", loss.item<double>() * n);
    sums.add("label_loss", label_loss.item<double>() * n);
    sums.add("mask_loss", mask_loss.item<double>() * static_cast<double>(n_valid));
    sums.add("valid_rows", static_cast<double>(n_valid));
    const at::Tensor said = out.label_logit.gt(0);
    const at::Tensor correct = said.eq(valid);
    sums.add("correct", correct.sum().item<double>());
    sums.add("tp", (said & valid).sum().item<double>());
    sums.add("fp", (said & ~valid).sum().item<double>());
    sums.add("fn", (~said & valid).sum().item<double>());
    const at::Tensor kind = batch.at("kind").cpu(), set = batch.at("set").cpu(),
                     right = correct.cpu();
    for (int64_t k = 0; k < 3; ++k) {
      const at::Tensor in = kind.eq(k);
      sums.add("kind" + std::to_string(k) + "_rows", in.sum().item<double>());
      sums.add("kind" + std::to_string(k) + "_correct", (right & in).sum().item<double>());
    }
    // Mask IoU of valid rows at probability 0.5, per row.
    const at::Tensor predicted = out.mask_logits.gt(0), truth = batch.at("mask").gt(0.5);
    const at::Tensor inter = (predicted & truth).flatten(1).sum(1).to(torch::kDouble);
    const at::Tensor uni = (predicted | truth).flatten(1).sum(1).to(torch::kDouble);
    const at::Tensor iou =
        torch::where(uni.gt(0), inter / uni.clamp_min(1), torch::ones_like(uni)).cpu();
    const at::Tensor valid_cpu = valid.cpu();
    for (int64_t s = 0; s < 3; ++s) {
      const at::Tensor in = set.eq(s);
      const std::string name = set_name(s);
      sums.add(name + "_rows", in.sum().item<double>());
      sums.add(name + "_correct", (right & in).sum().item<double>());
      sums.add(name + "_valid", (valid_cpu & in).sum().item<double>());
      sums.add(name + "_iou", iou.masked_select(valid_cpu & in).sum().item<double>());
    }
    sums.add("iou", iou.masked_select(valid_cpu).sum().item<double>());
    return loss;
  }

  std::vector<std::string> metric_names() const override {
    return {"loss",
            "label_loss",
            "mask_loss",
            "accuracy",
            "precision",
            "recall",
            "mask_iou",
            "accuracy_kind0",
            "accuracy_kind1",
            "accuracy_kind2",
            "accuracy_single",
            "accuracy_multi_similar",
            "accuracy_multi_different",
            "mask_iou_single",
            "mask_iou_multi"};
  }

  std::vector<double> metrics(const MetricSums& s) const override {
    MetricSums multi;
    multi.add("iou", s.get("multi_similar_iou") + s.get("multi_different_iou"));
    multi.add("valid", s.get("multi_similar_valid") + s.get("multi_different_valid"));
    multi.add("tp_fp", s.get("tp") + s.get("fp"));
    multi.add("tp", s.get("tp"));
    multi.add("tp_fn", s.get("tp") + s.get("fn"));
    return {s.ratio("loss", "rows"),
            s.ratio("label_loss", "rows"),
            s.ratio("mask_loss", "valid_rows"),
            s.ratio("correct", "rows"),
            multi.ratio("tp", "tp_fp"),
            multi.ratio("tp", "tp_fn"),
            s.ratio("iou", "valid_rows"),
            s.ratio("kind0_correct", "kind0_rows"),
            s.ratio("kind1_correct", "kind1_rows"),
            s.ratio("kind2_correct", "kind2_rows"),
            s.ratio("single_correct", "single_rows"),
            s.ratio("multi_similar_correct", "multi_similar_rows"),
            s.ratio("multi_different_correct", "multi_different_rows"),
            s.ratio("single_iou", "single_valid"),
            multi.ratio("iou", "valid")};
  }

  std::string model_options_json() const override {
    return nlohmann::json{{"network", nlohmann::json::parse(to_json(options_))},
                          {"input_size", input_size_}}
        .dump();
  }

 private:
  static std::vector<int64_t> to_vector(const at::Tensor& t) {
    const at::Tensor c = t.to(torch::kLong).contiguous();
    return {c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel()};
  }
  static std::string set_name(int64_t s) {
    return s == kSingle ? "single" : s == kMultiSimilar ? "multi_similar" : "multi_different";
  }

  // Single pairs keep their image in the sequence (frames_crop[frame]).
  TensorMap read_singles(int64_t first, int64_t end) const {
    TensorMap t = read_common(singles_, first, end);
    const int64_t n = end - first;
    const int64_t crop = t.at("mask").size(1);
    at::Tensor rgb = torch::empty({n, crop, crop, 3}, torch::kByte);
    // Rows of one sequence come together: one read of its frames each.
    int64_t i = 0;
    while (i < n) {
      const int64_t s = single_sequence_[static_cast<size_t>(first + i)];
      int64_t j = i;
      int64_t lo = INT64_MAX, hi = -1;
      while (j < n && single_sequence_[static_cast<size_t>(first + j)] == s) {
        const int64_t f = single_frame_[static_cast<size_t>(first + j)];
        lo = std::min(lo, f);
        hi = std::max(hi, f);
        ++j;
      }
      const std::string path = schema::sequence(store_.sequences()[static_cast<size_t>(s)].id) +
                               "/" + schema::kFramesCrop;
      const at::Tensor frames = read_rows_tensor<uint8_t>(store_, path, lo, hi + 1);
      for (int64_t k = i; k < j; ++k) {
        const int64_t f = single_frame_[static_cast<size_t>(first + k)] - lo;
        if (f >= frames.size(0))
          throw_input_error(store_.path().string(), "a pair names frame " + std::to_string(f + lo) +
                                                        " beyond its sequence's crops");
        rgb[k].copy_(frames[f]);
      }
      i = j;
    }
    t["rgb"] = rgb;
    t["set"] = torch::full({n}, int64_t{kSingle}, torch::kLong);
    return t;
  }

  TensorMap read_multi(int64_t first, int64_t end) const {
    TensorMap t = read_common(multi_, first, end);
    t["rgb"] = read_rows_tensor<uint8_t>(store_, multi_ + "/" + schema::kRgb, first, end);
    t["set"] = multi_set_.slice(0, first, end).clone();
    return t;
  }

  TensorMap read_common(const std::string& g, int64_t first, int64_t end) const {
    return {{"flow", read_rows_tensor<int16_t>(store_, g + "/" + schema::kFlow, first, end)},
            {"mask", read_rows_tensor<uint8_t>(store_, g + "/" + schema::kMask, first, end)},
            {"audio", read_rows_tensor<float>(store_, g + "/" + schema::kAudio, first, end)},
            {"label", read_rows_tensor<uint8_t>(store_, g + "/" + schema::kLabel, first, end)},
            {"kind", read_rows_tensor<int32_t>(store_, g + "/" + schema::kKind, first, end)}};
  }

  const TrainingStore& store_;
  std::string singles_, multi_;
  std::vector<int64_t> single_sequence_, single_frame_;
  at::Tensor multi_set_;
  int64_t n_single_ = 0, n_multi_ = 0;
  bool has_multi_ = false;
  std::vector<std::string> recordings_;
  AudioAugmentation augmentation_;
  bool flip_ = true;
  int64_t input_size_ = 128;
  double mask_weight_ = 1;
  bool mask_dice_ = true;
  models::MavNetOptions options_;
  models::MavNet net_{nullptr};
};

}  // namespace

std::unique_ptr<TrainTask> make_mavnet_task(const TrainConfig& config, const TrainingStore& store) {
  return std::make_unique<MavNetTask>(config, store);
}

}  // namespace fbd::train
