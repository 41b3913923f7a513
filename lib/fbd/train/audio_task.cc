// Task `audio`: the audio encoder pretrained as a classifier of the impact's
// material (and, with --object-head, the object) on A_impact of every
// training sequence, as the study pretrained it on its own recordings.
#include <torch/torch.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "fbd/core/error.h"
#include "fbd/core/material.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/train/audio_windows.h"
#include "fbd/train/model_options.h"
#include "fbd/train/tasks.h"

namespace fbd::train {

namespace {

namespace schema = dataset::schema;
namespace F = torch::nn::functional;

class AudioTask : public TrainTask {
 public:
  AudioTask(const TrainConfig& config, const TrainingStore& store) {
    std::vector<at::Tensor> clips;
    std::vector<int64_t> materials, objects_of_rows;
    std::set<std::string> object_names;
    for (const SequenceInfo& q : store.sequences())
      if (q.split == "train") object_names.insert(q.object);
    objects_.assign(object_names.begin(), object_names.end());
    for (const SequenceInfo& q : store.sequences()) {
      if (q.split != "train") continue;
      const std::string path = schema::sequence(q.id) + "/" + schema::kImpactAudio;
      if (!store.h5().exists(path)) continue;
      const Material m = [&] {
        try {
          return parse_material(q.material);
        } catch (const Error&) {
          throw_input_error(store.path().string(), "sequence " + q.id + " has material '" +
                                                       q.material + "', not a known one");
        }
      }();
      clips.push_back(read_rows_tensor<float>(store, path, 0, store.h5().dims(path).at(0)));
      materials.push_back(std::find(kAllMaterials.begin(), kAllMaterials.end(), m) -
                          kAllMaterials.begin());
      objects_of_rows.push_back(std::find(objects_.begin(), objects_.end(), q.object) -
                                objects_.begin());
      recordings_.push_back(q.clip_id);
    }
    if (clips.empty())
      throw_input_error(store.path().string(),
                        "has no training sequences with an impact clip (a_impact)");
    const int64_t length = clips.front().size(0);
    for (const auto& c : clips)
      if (c.size(0) != length)
        throw_input_error(store.path().string(), "impact clips differ in length");
    audio_ = torch::stack(clips);
    material_ = torch::tensor(materials, torch::kLong);
    object_ = torch::tensor(objects_of_rows, torch::kLong);
    augmentation_ = {config.augment_shift_samples, config.augment_gain_db,
                     config.augment_noise_snr_db};
    options_ =
        audio_encoder_options(config, store.audio_rate_hz(),
                              config.object_head ? static_cast<int64_t>(objects_.size()) : 0);
    net_ = models::AudioEncoder(options_);
  }

  Task task() const override { return Task::kAudio; }
  std::shared_ptr<torch::nn::Module> module() override { return net_.ptr(); }
  const std::vector<std::string>& row_recordings() const override { return recordings_; }

  TensorMap read_rows(int64_t first, int64_t end) const override {
    return {{"audio", audio_.slice(0, first, end)},
            {"material", material_.slice(0, first, end)},
            {"object", object_.slice(0, first, end)}};
  }

  TensorMap prepare(TensorMap rows, uint64_t seed, bool augment) const override {
    if (!augment) return rows;
    at::Tensor& audio = rows.at("audio");
    std::vector<int64_t> starts = draw_shifts(audio.size(0), augmentation_, seed);
    for (auto& s : starts) s = -s;  // a later impact: the window starts earlier
    audio = apply_gain_and_noise(crop_windows(audio, starts, audio.size(1)), augmentation_, seed);
    return rows;
  }

  at::Tensor loss(const TensorMap& batch, MetricSums& sums) override {
    const auto logits = net_->classify(batch.at("audio"));
    const at::Tensor& material = batch.at("material");
    at::Tensor loss = F::cross_entropy(logits.material, material);
    const double n = static_cast<double>(material.size(0));
    sums.add("rows", n);
    sums.add("material_correct", logits.material.argmax(1).eq(material).sum().item<double>());
    if (logits.object.defined()) {
      const at::Tensor& object = batch.at("object");
      loss = loss + F::cross_entropy(logits.object, object);
      sums.add("object_correct", logits.object.argmax(1).eq(object).sum().item<double>());
      sums.add("object_rows", n);
    }
    sums.add("loss", loss.item<double>() * n);
    return loss;
  }

  std::vector<std::string> metric_names() const override {
    return {"loss", "material_accuracy", "object_accuracy"};
  }
  std::vector<double> metrics(const MetricSums& s) const override {
    return {s.ratio("loss", "rows"), s.ratio("material_correct", "rows"),
            s.ratio("object_correct", "object_rows")};
  }

  std::string model_options_json() const override {
    std::vector<std::string> materials;
    for (Material m : kAllMaterials) materials.push_back(to_string(m));
    return nlohmann::json{{"encoder", nlohmann::json::parse(to_json(options_))},
                          {"materials", materials},
                          {"objects", objects_}}
        .dump();
  }

 private:
  models::AudioEncoderOptions options_;
  models::AudioEncoder net_{nullptr};
  AudioAugmentation augmentation_;
  std::vector<std::string> objects_;
  std::vector<std::string> recordings_;
  at::Tensor audio_, material_, object_;
};

}  // namespace

std::unique_ptr<TrainTask> make_audio_task(const TrainConfig& config, const TrainingStore& store) {
  return std::make_unique<AudioTask>(config, store);
}

}  // namespace fbd::train
