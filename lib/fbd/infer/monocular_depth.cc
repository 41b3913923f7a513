#include "fbd/infer/monocular_depth.h"

#include <torch/torch.h>

#include "fbd/core/error.h"
#include "fbd/models/monodepth.h"
#include "fbd/train/model_file.h"
#include "fbd/train/model_options.h"

namespace fbd::infer {

namespace {

class MonodepthDepth : public MonocularDepth {
 public:
  explicit MonodepthDepth(const std::filesystem::path& file) : path_(file) {
    const train::ModelInfo info = train::read_model_info(file);
    if (info.task != train::Task::kMonodepth)
      throw_input_error(file.string(), "is a model of the " + train::to_string(info.task) +
                                           " task, not monodepth");
    net_ = models::Monodepth(train::monodepth_options_from_json(info.options_json));
    train::load_model_weights(file, *net_, train::Task::kMonodepth);
    net_->eval();
  }

  cv::Mat predict(const cv::Mat& rgb) const override {
    if (rgb.type() != CV_8UC3 || rgb.empty())
      throw_input_error(path_.string(), "needs an 8-bit RGB frame");
    torch::NoGradGuard no_grad;
    const cv::Mat frame = rgb.isContinuous() ? rgb : rgb.clone();
    const torch::Tensor image = torch::from_blob(const_cast<uint8_t*>(frame.ptr<uint8_t>()),
                                                 {1, frame.rows, frame.cols, 3}, torch::kByte)
                                    .permute({0, 3, 1, 2})
                                    .to(torch::kFloat)
                                    .div(255.0);
    const torch::Tensor depth = net_->predict_depth(image)[0][0].contiguous();
    cv::Mat out(frame.rows, frame.cols, CV_32FC1);
    std::memcpy(out.ptr<float>(), depth.data_ptr<float>(), out.total() * sizeof(float));
    return out;
  }

  vision::MonocularOutput output() const override { return vision::MonocularOutput::kMetricDepth; }
  const std::filesystem::path& path() const override { return path_; }

 private:
  std::filesystem::path path_;
  mutable models::Monodepth net_{nullptr};
};

}  // namespace

std::unique_ptr<MonocularDepth> load_monodepth(const std::filesystem::path& model_file) {
  return std::make_unique<MonodepthDepth>(model_file);
}

}  // namespace fbd::infer
