// Task `depth`: the depth regressor on /depth/train, one sample per sequence
// and frame-rate variant. The label is the distance; the network learns the
// delay from the highlight (the video contact) to the impact sound.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "fbd/core/acoustics.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/core/stats.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/train/audio_windows.h"
#include "fbd/train/depth_model.h"
#include "fbd/train/tasks.h"

namespace fbd::train {

namespace {

namespace schema = dataset::schema;

// An onset farther than this from where the distance puts the sound is
// another sound; the indirect target has no label for that row.
constexpr double kOnsetGateS = 0.02;
// Depth clips are small next to the pairs (the quick store's are 23 MB): held
// in memory, every epoch after the first read costs nothing. Larger sets are
// read block by block like the pairs.
constexpr int64_t kCachedAudioBytes = int64_t{512} << 20;

std::vector<int64_t> long_vector(const at::Tensor& t) {
  const at::Tensor c = t.to(torch::kLong).contiguous();
  return {c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel()};
}

class DepthTask : public TrainTask {
 public:
  DepthTask(const TrainConfig& config, const TrainingStore& store) : store_(store) {
    store.require_group("/depth", "depth");
    group_ = schema::depth("train");
    if (!store.h5().exists(schema::in(group_, schema::kDistance)) ||
        store.h5().dims(schema::in(group_, schema::kDistance)).at(0) == 0)
      throw_input_error(store.path().string(), "has no training depth samples (" + group_ + ")");
    const int64_t n = store.h5().dims(schema::in(group_, schema::kDistance)).at(0);
    clip_samples_ = store.h5().dims(schema::in(group_, schema::kAudio)).at(1);
    if (n * clip_samples_ * static_cast<int64_t>(sizeof(float)) <= kCachedAudioBytes)
      audio_ = read_rows_tensor<float>(store, schema::in(group_, schema::kAudio), 0, n);
    distance_ = read_rows_tensor<float>(store, schema::in(group_, schema::kDistance), 0, n);
    video_sample_ = long_vector(
        read_rows_tensor<int32_t>(store, schema::in(group_, schema::kVideoSample), 0, n));
    fps_ =
        long_vector(read_rows_tensor<int32_t>(store, schema::in(group_, schema::kDepthFps), 0, n));
    sequence_ =
        long_vector(read_rows_tensor<int32_t>(store, schema::in(group_, schema::kSequence), 0, n));
    const auto& seqs = store.sequences();
    for (int64_t s : sequence_) {
      if (s < 0 || s >= static_cast<int64_t>(seqs.size()))
        throw_input_error(store.path().string(), "a depth sample refers to sequence " +
                                                     std::to_string(s) + ", beyond the index");
      recordings_.push_back(seqs[static_cast<size_t>(s)].clip_id);
    }
    std::set<int64_t> rates(fps_.begin(), fps_.end());
    rates_.assign(rates.rbegin(), rates.rend());

    DepthModelOptions& o = options_;
    o.audio_rate_hz = store.audio_rate_hz();
    o.speed_of_sound_mps = speed_of_sound_mps(config.temperature_c);
    std::vector<double> leads(video_sample_.begin(), video_sample_.end());
    o.lead_samples = config.lead_samples >= 0 ? config.lead_samples
                                              : static_cast<int64_t>(std::lround(median(leads)));
    o.highlight_samples = config.highlight_samples;
    o.target = config.target == "indirect" ? DepthTarget::kOnset
               : config.highlight          ? DepthTarget::kDepth
                                           : DepthTarget::kArrival;
    double farthest_m = 0;
    for (int64_t i = 0; i < distance_.size(0); ++i)
      farthest_m = std::max(farthest_m, distance_[i].item<double>());
    const int64_t needed =
        o.lead_samples + config.augment_shift_samples +
        static_cast<int64_t>(std::ceil(1.15 * farthest_m / o.speed_of_sound_mps * o.audio_rate_hz));
    o.regressor.input_samples =
        config.input_samples > 0 ? config.input_samples : std::min(needed, clip_samples_);
    o.regressor.highlight = config.highlight;
    o.regressor.encoder_channels = config.encoder_channels;
    o.regressor.encoder_window_samples = config.encoder_window_samples;
    o.regressor.encoder_stride_samples = config.encoder_stride_samples;
    o.regressor.residual_channels = config.residual_channels;
    o.regressor.residual_blocks = config.residual_blocks;
    o.regressor.stem_stride = config.stem_stride;
    o.regressor.pooling = config.pooling == "time" ? models::DepthRegressorOptions::Pooling::kTime
                                                   : models::DepthRegressorOptions::Pooling::kMean;
    o.object_features = config.object_features;
    o.object.features = config.object_feature_dim;
    augmentation_ = {config.augment_shift_samples, config.augment_gain_db,
                     config.augment_noise_snr_db};

    if (o.target == DepthTarget::kOnset || o.object_features) read_sequence_times(store);
    // The output starts at the targets' mean, scaled by their spread.
    std::vector<double> targets;
    for (size_t i = 0; i < video_sample_.size(); ++i) {
      const double d = distance_[static_cast<int64_t>(i)].item<double>();
      const double lead_m = o.speed_of_sound_mps * o.lead_samples / o.audio_rate_hz;
      if (o.target == DepthTarget::kDepth) targets.push_back(d);
      if (o.target == DepthTarget::kArrival) targets.push_back(d + lead_m);
      if (o.target == DepthTarget::kOnset && onset_sample_[i] >= 0)
        targets.push_back(lead_m + o.speed_of_sound_mps * (onset_sample_[i] - video_sample_[i]) /
                                       o.audio_rate_hz);
    }
    if (targets.empty())
      throw_input_error(store.path().string(),
                        "no depth sample has an impact onset near where its "
                        "distance puts the sound (indirect target)");
    o.regressor.output_offset = mean(targets);
    o.regressor.output_scale = std::max(0.1, (targets.size() > 1 ? stddev(targets) : 1.0));
    net_ = DepthModel(o);
    if (o.target == DepthTarget::kOnset)
      log::info("depth: indirect target, ", targets.size(), " of ", video_sample_.size(),
                " samples have an onset label");
  }

  Task task() const override { return Task::kDepth; }
  std::shared_ptr<torch::nn::Module> module() override { return net_.ptr(); }
  const std::vector<std::string>& row_recordings() const override { return recordings_; }

  TensorMap read_rows(int64_t first, int64_t end) const override {
    TensorMap t{
        {"audio", audio_.defined() ? audio_.slice(0, first, end)
                                   : read_rows_tensor<float>(
                                         store_, schema::in(group_, schema::kAudio), first, end)},
        {"distance_m", distance_.slice(0, first, end).clone()},
        {"row", torch::arange(first, end, torch::kLong)}};
    if (options_.object_features) {
      std::vector<at::Tensor> crops;
      for (int64_t r = first; r < end; ++r) {
        const size_t k = static_cast<size_t>(r);
        const std::string path =
            schema::sequence(store_.sequences()[static_cast<size_t>(sequence_[k])].id) + "/" +
            schema::kFramesCrop;
        crops.push_back(
            read_rows_tensor<uint8_t>(store_, path, crop_frame_[k], crop_frame_[k] + 1)[0]);
      }
      t["crop"] = torch::stack(crops);
    }
    return t;
  }

  TensorMap prepare(TensorMap rows, uint64_t seed, bool augment) const override {
    const std::vector<int64_t> row = long_vector(rows.at("row"));
    const int64_t n = static_cast<int64_t>(row.size());
    std::vector<int64_t> video(row.size()), onset(row.size());
    for (size_t i = 0; i < row.size(); ++i) {
      video[i] = video_sample_[static_cast<size_t>(row[i])];
      onset[i] = onset_sample_.empty() ? -1 : onset_sample_[static_cast<size_t>(row[i])];
    }
    const std::vector<int64_t> shift =
        augment ? draw_shifts(n, augmentation_, seed) : std::vector<int64_t>(row.size(), 0);
    DepthInput in = make_depth_input(rows.at("audio"), video, shift, options_);
    if (augment) {
      // Gain and noise on the audio channel only; the highlight stays 0/1.
      in.input.select(1, 0).copy_(
          apply_gain_and_noise(in.input.select(1, 0).contiguous(), augmentation_, seed));
    }
    TensorMap out{{"input", in.input},
                  {"distance_m", rows.at("distance_m")},
                  {"video_offset_m", in.video_offset_m}};
    if (options_.target == DepthTarget::kOnset) {
      std::vector<float> target(row.size(), 0.0f), known(row.size(), 0.0f);
      for (size_t i = 0; i < row.size(); ++i) {
        if (onset[i] < 0) continue;
        target[i] = static_cast<float>(options_.speed_of_sound_mps * (onset[i] - in.starts[i]) /
                                       options_.audio_rate_hz);
        known[i] = 1.0f;
      }
      out["onset_m"] = torch::tensor(target);
      out["onset_known"] = torch::tensor(known);
    }
    std::vector<int64_t> fps(row.size());
    for (size_t i = 0; i < row.size(); ++i) fps[i] = fps_[static_cast<size_t>(row[i])];
    out["fps"] = torch::tensor(fps, torch::kLong);
    if (options_.object_features)
      out["crop"] = rows.at("crop").to(torch::kFloat).div(255.0).permute({0, 3, 1, 2}).contiguous();
    return out;
  }

  at::Tensor loss(const TensorMap& batch, MetricSums& sums) override {
    const at::Tensor output = options_.object_features
                                  ? net_->forward(batch.at("input"), batch.at("crop"))
                                  : net_->forward(batch.at("input"));
    const at::Tensor& truth = batch.at("distance_m");
    const at::Tensor depth = net_->depth_from_output(output, batch.at("video_offset_m"));
    at::Tensor loss;
    if (options_.target == DepthTarget::kOnset) {
      const at::Tensor known = batch.at("onset_known");
      loss = ((output - batch.at("onset_m")).pow(2) * known).sum() / known.sum().clamp_min(1);
    } else {
      loss = (depth - truth).pow(2).mean();
    }
    torch::NoGradGuard no_grad;
    const double n = static_cast<double>(truth.size(0));
    sums.add("rows", n);
    sums.add("loss", loss.item<double>() * n);
    const at::Tensor err = (depth - truth).abs().to(torch::kDouble).cpu();
    const at::Tensor rel = (err / truth.to(torch::kDouble).cpu().clamp_min(1e-3));
    const at::Tensor fps = batch.at("fps").cpu();
    for (int64_t i = 0; i < err.size(0); ++i) {
      const double e = err[i].item<double>();
      sums.values["abs_err_m"].push_back(e);
      sums.values["abs_rel"].push_back(rel[i].item<double>());
      sums.values["abs_err_m_" + std::to_string(fps[i].item<int64_t>())].push_back(e);
    }
    return loss;
  }

  std::vector<std::string> metric_names() const override {
    std::vector<std::string> names{"loss", "mae_m", "median_abs_err_m", "p75_abs_err_m",
                                   "median_abs_rel"};
    for (int64_t r : rates_) names.push_back("median_abs_err_m_" + std::to_string(r) + "fps");
    return names;
  }

  std::vector<double> metrics(const MetricSums& s) const override {
    auto values = [&](const std::string& k) {
      const auto it = s.values.find(k);
      return it == s.values.end() ? std::vector<double>{} : it->second;
    };
    auto med = [&](const std::string& k, double q) {
      const auto v = values(k);
      return v.empty() ? std::nan("") : percentile(v, 100 * q);
    };
    const auto err = values("abs_err_m");
    std::vector<double> out{s.ratio("loss", "rows"), err.empty() ? std::nan("") : mean(err),
                            med("abs_err_m", 0.5), med("abs_err_m", 0.75), med("abs_rel", 0.5)};
    for (int64_t r : rates_) out.push_back(med("abs_err_m_" + std::to_string(r), 0.5));
    return out;
  }

  std::string model_options_json() const override { return to_json(options_); }

 private:
  // Onset labels (indirect target) and the crop frame at the contact (object
  // features) need each sequence's times.
  void read_sequence_times(const TrainingStore& store) {
    std::map<int64_t, std::vector<double>> onsets, frame_times;
    std::map<int64_t, std::map<int64_t, double>> video_time;
    for (int64_t s : std::set<int64_t>(sequence_.begin(), sequence_.end())) {
      const std::string g = schema::sequence(store.sequences()[static_cast<size_t>(s)].id) + "/";
      if (store.h5().exists(g + schema::kOnsets))
        onsets[s] = store.h5().read<double>(g + schema::kOnsets);
      frame_times[s] = store.h5().read<double>(g + schema::kTimes);
      const auto rates = store.h5().read<int32_t>(g + schema::kVideoTimeFps);
      const auto times = store.h5().read<double>(g + schema::kVideoTime);
      for (size_t i = 0; i < rates.size() && i < times.size(); ++i)
        video_time[s][rates[i]] = times[i];
    }
    const double v = options_.speed_of_sound_mps, rate = options_.audio_rate_hz;
    for (size_t i = 0; i < sequence_.size(); ++i) {
      const int64_t s = sequence_[i];
      const auto vt = video_time[s].find(fps_[i]);
      if (vt == video_time[s].end())
        throw_input_error(store.path().string(), "a depth sample's sequence has no video time at " +
                                                     std::to_string(fps_[i]) + " fps");
      const double t_video = vt->second;
      // The clip's sample 0 on the recording's timeline.
      const double t0 = t_video - video_sample_[i] / rate;
      const double expected = t_video + distance_[static_cast<int64_t>(i)].item<double>() / v;
      int64_t best = -1;
      double gap = kOnsetGateS;
      for (double t : onsets[s])
        if (std::abs(t - expected) <= gap) {
          gap = std::abs(t - expected);
          best = std::lround((t - t0) * rate);
        }
      onset_sample_.push_back(best);
      const auto& ft = frame_times[s];
      crop_frame_.push_back(std::min_element(ft.begin(), ft.end(),
                                             [&](double a, double b) {
                                               return std::abs(a - t_video) < std::abs(b - t_video);
                                             }) -
                            ft.begin());
    }
  }

  const TrainingStore& store_;
  std::string group_;
  int64_t clip_samples_ = 0;
  at::Tensor audio_;  // all clips, when they fit kCachedAudioBytes
  at::Tensor distance_;
  std::vector<int64_t> video_sample_, fps_, sequence_, onset_sample_, crop_frame_, rates_;
  std::vector<std::string> recordings_;
  AudioAugmentation augmentation_;
  DepthModelOptions options_;
  DepthModel net_{nullptr};
};

}  // namespace

std::unique_ptr<TrainTask> make_depth_task(const TrainConfig& config, const TrainingStore& store) {
  return std::make_unique<DepthTask>(config, store);
}

}  // namespace fbd::train
