#include "fbd/infer/correspondence_net.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "fbd/core/error.h"
#include "fbd/models/mavnet.h"
#include "fbd/train/model_file.h"
#include "fbd/train/model_options.h"
#include "fbd/train/pair_tensor.h"

namespace fbd::infer {

struct CorrespondenceNet::Impl {
  models::MavNet net{nullptr};
  int64_t input_size = 0;
};

namespace {
// Pairs per forward pass: enough to fill the cores, little memory.
constexpr size_t kBatch = 32;
}  // namespace

CorrespondenceNet::CorrespondenceNet(const std::filesystem::path& model_file)
    : path_(model_file), impl_(std::make_unique<Impl>()) {
  const train::ModelInfo info = train::read_model_info(model_file);
  if (info.task != train::Task::kMavNet)
    throw_input_error(model_file.string(),
                      "is a model of the " + train::to_string(info.task) + " task, not mavnet");
  nlohmann::json options;
  try {
    options = nlohmann::json::parse(info.options_json);
    impl_->input_size = options.at("input_size").get<int64_t>();
    impl_->net = models::MavNet(train::mavnet_options_from_json(options.at("network").dump()));
  } catch (const nlohmann::json::exception& e) {
    throw_input_error(model_file.string(), std::string("network options: ") + e.what());
  }
  train::load_model_weights(model_file, *impl_->net, train::Task::kMavNet);
  impl_->net->eval();
}

CorrespondenceNet::~CorrespondenceNet() = default;

std::vector<PairScore> CorrespondenceNet::score(
    const std::vector<clip::PairInput>& pairs, const std::vector<std::vector<float>>& audio) const {
  if (pairs.size() != audio.size())
    throw_internal_error("correspondence", "one audio clip per pair");
  torch::NoGradGuard no_grad;
  std::vector<PairScore> out;
  out.reserve(pairs.size());
  for (size_t first = 0; first < pairs.size(); first += kBatch) {
    const size_t end = std::min(pairs.size(), first + kBatch);
    std::vector<torch::Tensor> rgbf, sound;
    for (size_t i = first; i < end; ++i) {
      rgbf.push_back(train::rgbf_tensor(pairs[i]));
      if (audio[i].size() != audio[first].size())
        throw_internal_error("correspondence", "audio clips of one length");
      sound.push_back(torch::from_blob(const_cast<float*>(audio[i].data()),
                                       {static_cast<int64_t>(audio[i].size())}, torch::kFloat)
                          .clone());
    }
    const torch::Tensor input = train::resize_rgbf(torch::cat(rgbf, 0), impl_->input_size);
    const models::MavNetOutput y = impl_->net->forward(input, torch::stack(sound));
    const int crop_h = pairs[first].rgb.rows, crop_w = pairs[first].rgb.cols;
    // The mask back at the crop's size: logits above 0 are the object.
    const std::vector<int64_t> size{crop_h, crop_w};
    const torch::Tensor mask =
        torch::upsample_bilinear2d(y.mask_logits, at::IntArrayRef(size), false)
            .gt(0)
            .to(torch::kByte)
            .mul(255)
            .contiguous();
    const torch::Tensor prob = torch::sigmoid(y.label_logit).contiguous();
    for (size_t i = first; i < end; ++i) {
      const int64_t k = static_cast<int64_t>(i - first);
      PairScore s;
      s.pair_probability = prob[k].item<float>();
      s.mask = cv::Mat(crop_h, crop_w, CV_8UC1, mask[k][0].data_ptr<uint8_t>()).clone();
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace fbd::infer
