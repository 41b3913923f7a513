// Task `monodepth`: Monodepth2's depth network fine-tuned, as the study did,
// on the sparse LiDAR depth maps the builder projects from the anchor scans:
// one frame per training sequence (frame_full) and its depth_map, the loss
// on the pixels with a LiDAR depth only. The metrics are the depth
// literature's map metrics on those pixels (vision/depth_map_metrics.h).
#include <torch/torch.h>

#include <opencv2/core.hpp>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/core/stats.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/models/imported_weights.h"
#include "fbd/models/monodepth.h"
#include "fbd/train/model_options.h"
#include "fbd/train/tasks.h"
#include "fbd/vision/depth_map_metrics.h"

namespace fbd::train {

namespace {

namespace schema = dataset::schema;
namespace F = torch::nn::functional;

const char* const kMapMetrics[] = {"abs_rel", "sq_rel", "rmse_m", "rmse_log",
                                   "delta1",  "delta2", "delta3"};

// Monodepth2's edge-aware smoothness: disparity gradients, normalised by the
// map's mean so the term does not favour small disparities, count less where
// the image has an edge.
at::Tensor edge_aware_smoothness(const at::Tensor& disparity, const at::Tensor& image) {
  const at::Tensor d = disparity / (disparity.mean({2, 3}, true) + 1e-7);
  auto dx = [](const at::Tensor& t) {
    return (t.narrow(3, 0, t.size(3) - 1) - t.narrow(3, 1, t.size(3) - 1)).abs();
  };
  auto dy = [](const at::Tensor& t) {
    return (t.narrow(2, 0, t.size(2) - 1) - t.narrow(2, 1, t.size(2) - 1)).abs();
  };
  const at::Tensor wx = torch::exp(-dx(image).mean(1, true));
  const at::Tensor wy = torch::exp(-dy(image).mean(1, true));
  return (dx(d) * wx).mean() + (dy(d) * wy).mean();
}

// x [B, C, h, w] bilinearly to the size of `like`'s last two axes.
at::Tensor resized(const at::Tensor& x, const at::Tensor& like) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{like.size(2), like.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

cv::Mat as_mat(const at::Tensor& map) {  // [H, W] float CPU contiguous
  return cv::Mat(static_cast<int>(map.size(0)), static_cast<int>(map.size(1)), CV_32FC1,
                 map.data_ptr<float>());
}

class MonodepthTask : public TrainTask {
 public:
  MonodepthTask(const TrainConfig& config, const TrainingStore& store) : config_(config) {
    std::vector<at::Tensor> images, maps;
    for (const SequenceInfo& s : store.sequences()) {
      if (s.split != "train") continue;
      const std::string g = schema::sequence(s.id) + "/";
      if (!store.h5().exists(g + schema::kDepthMap) || !store.h5().exists(g + schema::kFrameFull))
        continue;
      const at::Tensor image = read_rows_tensor<uint8_t>(
          store, g + schema::kFrameFull, 0, store.h5().dims(g + schema::kFrameFull)[0]);
      const at::Tensor map = read_rows_tensor<float>(store, g + schema::kDepthMap, 0,
                                                     store.h5().dims(g + schema::kDepthMap)[0]);
      if (!images.empty() &&
          (image.sizes() != images.front().sizes() || map.sizes() != maps.front().sizes()))
        throw_input_error(store.path().string(),
                          "sequence " + s.id + "'s frame_full or depth_map is " +
                              c10::str(image.sizes()) + " / " + c10::str(map.sizes()) +
                              ", unlike the others' " + c10::str(images.front().sizes()));
      if (map.size(0) != image.size(0) || map.size(1) != image.size(1))
        throw_input_error(store.path().string(),
                          "sequence " + s.id + "'s depth_map does not match its frame_full");
      images.push_back(image);
      maps.push_back(map);
      recordings_.push_back(s.clip_id);
    }
    if (images.empty())
      throw_input_error(store.path().string(),
                        "has no training sequence with a LiDAR depth map (depth_map is written "
                        "only for clips with anchor scans: build with --rig and the scans)");
    images_ = torch::stack(images);  // [N, H, W, 3] uint8: a quick store's ~200 frames are 22 MB
    maps_ = torch::stack(maps);      // [N, H, W] float
    log::info("monodepth: ", images.size(), " training frames of ", images_.size(2), "x",
              images_.size(1), " (padded by reflection to ", (images_.size(2) + 31) / 32 * 32, "x",
              (images_.size(1) + 31) / 32 * 32, ")");

    l1_loss_ = config.map_loss == "l1";
    options_.scales = config.monodepth_scales;
    options_.min_depth_m = config.min_depth_m;
    options_.max_depth_m = config.max_depth_m;
    net_ = models::Monodepth(options_);
    if (!config.init.empty()) {
      models::load_imported_weights(
          models::read_imported_weights(config.init, "fbd-monodepth2-weights"), *net_, config.init);
      log::info("monodepth: starts from ", config.init.string());
    } else {
      log::info(
          "monodepth: trains from scratch (no --init weights from "
          "scripts/convert_monodepth2.py)");
    }
  }

  Task task() const override { return Task::kMonodepth; }
  std::shared_ptr<torch::nn::Module> module() override { return net_.ptr(); }
  const std::vector<std::string>& row_recordings() const override { return recordings_; }

  TensorMap read_rows(int64_t first, int64_t end) const override {
    return {{"image", images_.slice(0, first, end)}, {"depth_m", maps_.slice(0, first, end)}};
  }

  TensorMap prepare(TensorMap rows, uint64_t seed, bool augment) const override {
    at::Tensor image = rows.at("image").permute({0, 3, 1, 2}).to(torch::kFloat).div(255.0);
    at::Tensor depth = rows.at("depth_m").unsqueeze(1).clone();
    if (augment) {
      SeededDraw draw(seed);
      image = image.clone();
      for (int64_t i = 0; i < image.size(0); ++i) {
        if (draw.chance(0.5)) {  // a mirrored scene is as likely a scene
          image[i].copy_(image[i].flip({2}));
          depth[i].copy_(depth[i].flip({2}));
        }
        if (!config_.augment_color) continue;
        const double brightness = 0.8 + 0.4 * draw.unit(), contrast = 0.8 + 0.4 * draw.unit(),
                     saturation = 0.8 + 0.4 * draw.unit();
        at::Tensor x = image[i] * brightness;
        x = (x - x.mean()) * contrast + x.mean();
        const at::Tensor gray = x.mean(0, true);
        image[i].copy_(((x - gray) * saturation + gray).clamp(0, 1));
      }
    }
    return {{"image", models::pad_to_32(image, true)},
            {"depth_m", models::pad_to_32(depth, false, 0)},
            {"height", torch::tensor(rows.at("image").size(1))},
            {"width", torch::tensor(rows.at("image").size(2))}};
  }

  at::Tensor loss(const TensorMap& batch, MetricSums& sums) override {
    const at::Tensor& image = batch.at("image");
    const at::Tensor& truth = batch.at("depth_m");
    const at::Tensor valid = truth.gt(0);
    // The batch's LiDAR pixels, once for every scale.
    const bool scanned = valid.any().item<bool>();
    const at::Tensor t = scanned ? truth.masked_select(valid) : at::Tensor();
    const std::vector<at::Tensor> disparity = net_->forward(image);
    at::Tensor loss = torch::zeros({}, image.options());
    at::Tensor full_depth;
    for (size_t s = 0; s < disparity.size(); ++s) {
      // Every scale is scored at the full size (Monodepth2's choice: coarse
      // scales then cannot hide holes in the texture-less areas).
      const at::Tensor up = s == 0 ? disparity[s] : resized(disparity[s], image);
      const at::Tensor depth = net_->depth_from_disparity(up);
      if (s == 0) full_depth = depth;
      at::Tensor term;
      if (!scanned) {
        term = depth.sum() * 0;  // no LiDAR pixel in the batch: only the smoothness speaks
      } else if (l1_loss_) {
        term = (depth.masked_select(valid) - t).abs().mean();
      } else {
        const at::Tensor g = torch::log(depth.masked_select(valid)) - torch::log(t);
        term = (g.pow(2).mean() - config_.silog_lambda * g.mean().pow(2)).clamp_min(1e-8).sqrt();
      }
      const at::Tensor scaled_image = s == 0 ? image : resized(image, disparity[s]);
      loss = loss + term +
             config_.smoothness_weight / static_cast<double>(1 << s) *
                 edge_aware_smoothness(disparity[s], scaled_image);
    }
    loss = loss / static_cast<double>(disparity.size());

    torch::NoGradGuard no_grad;
    const double n = static_cast<double>(image.size(0));
    sums.add("rows", n);
    sums.add("loss", loss.item<double>() * n);
    const int64_t h = batch.at("height").item<int64_t>(), w = batch.at("width").item<int64_t>();
    const at::Tensor p = full_depth.slice(2, 0, h).slice(3, 0, w).squeeze(1).cpu().contiguous();
    const at::Tensor tr = truth.slice(2, 0, h).slice(3, 0, w).squeeze(1).cpu().contiguous();
    vision::DepthMapMetricOptions metric_options;
    metric_options.min_depth_m = options_.min_depth_m;
    metric_options.max_depth_m = options_.max_depth_m;
    for (int64_t i = 0; i < p.size(0); ++i) {
      const at::Tensor pi = p[i].contiguous(), ti = tr[i].contiguous();
      const vision::DepthMapMetrics m =
          vision::depth_map_metrics(as_mat(pi), as_mat(ti), {}, metric_options);
      if (m.images == 0) continue;
      const double values[] = {m.abs_rel, m.sq_rel, m.rmse_m, m.rmse_log,
                               m.delta1,  m.delta2, m.delta3};
      for (size_t k = 0; k < std::size(kMapMetrics); ++k)
        sums.values[kMapMetrics[k]].push_back(values[k]);
    }
    return loss;
  }

  std::vector<std::string> metric_names() const override {
    std::vector<std::string> names{"loss"};
    for (const char* m : kMapMetrics) names.push_back(m);
    return names;
  }

  std::vector<double> metrics(const MetricSums& s) const override {
    std::vector<double> out{s.ratio("loss", "rows")};
    for (const char* m : kMapMetrics) {
      const auto it = s.values.find(m);
      // Per frame, then the mean over frames.
      out.push_back(it == s.values.end() || it->second.empty() ? std::nan("") : mean(it->second));
    }
    return out;
  }

  std::string model_options_json() const override { return to_json(options_); }

 private:
  TrainConfig config_;
  bool l1_loss_ = false;  // --map-loss l1; else silog
  at::Tensor images_, maps_;
  std::vector<std::string> recordings_;
  models::MonodepthOptions options_;
  models::Monodepth net_{nullptr};
};

}  // namespace

std::unique_ptr<TrainTask> make_monodepth_task(const TrainConfig& config,
                                               const TrainingStore& store) {
  return std::make_unique<MonodepthTask>(config, store);
}

}  // namespace fbd::train
