#include "fbd/infer/depth_estimator.h"

#include <torch/torch.h>

#include <cmath>

#include "fbd/clip/depth_clip.h"
#include "fbd/core/error.h"
#include "fbd/train/depth_model.h"
#include "fbd/train/model_file.h"

namespace fbd::infer {

struct DepthEstimator::Impl {
  train::DepthModelOptions options;
  train::DepthModel model{nullptr};
};

DepthEstimator::DepthEstimator(const std::filesystem::path& model_file)
    : path_(model_file), impl_(std::make_unique<Impl>()) {
  const train::ModelInfo info = train::read_model_info(model_file);
  if (info.task != train::Task::kDepth)
    throw_input_error(model_file.string(),
                      "is a model of the " + train::to_string(info.task) + " task, not depth");
  impl_->options = train::depth_model_options_from_json(info.options_json);
  if (impl_->options.object_features)
    throw_input_error(model_file.string(),
                      "is an object-features depth model, which inference does not run yet "
                      "(it needs the object's crop at the contact)");
  impl_->model = train::DepthModel(impl_->options);
  train::load_model_weights(model_file, *impl_->model, train::Task::kDepth);
  impl_->model->eval();
}

DepthEstimator::~DepthEstimator() = default;

std::string DepthEstimator::variant() const {
  return train::variant_name(impl_->options);
}

int DepthEstimator::audio_rate_hz() const {
  return static_cast<int>(std::lround(impl_->options.audio_rate_hz));
}

double DepthEstimator::depth_m(const io::AudioTrack& track, double t_video_s) const {
  const train::DepthModelOptions& o = impl_->options;
  if (track.sample_rate_hz != audio_rate_hz())
    throw_input_error(path_.string(), "was trained on audio at " + std::to_string(audio_rate_hz()) +
                                          " Hz, not " + std::to_string(track.sample_rate_hz) +
                                          " Hz");
  // The window starts lead_samples before the contact, as at no training shift.
  const double rate = o.audio_rate_hz;
  const clip::DepthClip cut =
      clip::cut_depth_clip(track.samples, track.t_start_s, track.sample_rate_hz, t_video_s,
                           static_cast<double>(o.regressor.input_samples + o.lead_samples) / rate,
                           static_cast<double>(o.lead_samples) / rate);
  torch::NoGradGuard no_grad;
  const torch::Tensor audio =
      torch::from_blob(const_cast<float*>(cut.samples.data()),
                       {1, static_cast<int64_t>(cut.samples.size())}, torch::kFloat)
          .clone();
  const train::DepthInput in = train::make_depth_input(audio, {cut.contact_sample}, {0}, o);
  const torch::Tensor out = impl_->model->forward(in.input);
  return impl_->model->depth_from_output(out.reshape({-1}), in.video_offset_m)[0].item<double>();
}

}  // namespace fbd::infer
