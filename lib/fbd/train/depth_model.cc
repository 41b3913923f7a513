#include "fbd/train/depth_model.h"

#include <nlohmann/json.hpp>

#include "fbd/core/error.h"
#include "fbd/train/audio_windows.h"
#include "fbd/train/model_options.h"

namespace fbd::train {

using nlohmann::json;

DepthModelImpl::DepthModelImpl(const DepthModelOptions& options) : options_(options) {
  if (options.object_features) options_.regressor.object_features = options.object.features;
  regressor_ = register_module("regressor", models::DepthRegressor(options_.regressor));
  if (options.object_features)
    object_encoder_ = register_module("object_encoder", models::ObjectEncoder(options.object));
}

torch::Tensor DepthModelImpl::forward(const torch::Tensor& input, const torch::Tensor& crop) {
  if (!options_.object_features) return regressor_->forward(input);
  return regressor_->forward(input, object_encoder_->forward(crop));
}

torch::Tensor DepthModelImpl::depth_from_output(const torch::Tensor& output,
                                                const torch::Tensor& video_offset_m) const {
  // Arrival and onset are both measured from the window's start: the video
  // contact's own offset comes off to leave the flight.
  return options_.target == DepthTarget::kDepth ? output : output - video_offset_m;
}

DepthInput make_depth_input(const torch::Tensor& audio, const std::vector<int64_t>& video_sample,
                            const std::vector<int64_t>& shift, const DepthModelOptions& o) {
  const int64_t rows = audio.size(0), length = o.regressor.input_samples;
  if (static_cast<int64_t>(video_sample.size()) != rows ||
      static_cast<int64_t>(shift.size()) != rows)
    throw_internal_error("depth input", "one video sample and one shift per row");
  DepthInput d;
  std::vector<float> offset_m(static_cast<size_t>(rows));
  for (int64_t i = 0; i < rows; ++i) {
    const size_t k = static_cast<size_t>(i);
    d.starts.push_back(video_sample[k] - o.lead_samples - shift[k]);
    offset_m[k] = static_cast<float>(o.speed_of_sound_mps * (video_sample[k] - d.starts.back()) /
                                     o.audio_rate_hz);
  }
  const torch::Tensor window = crop_windows(audio, d.starts, length);
  if (o.regressor.highlight) {
    torch::Tensor mark = torch::zeros_like(window);
    for (int64_t i = 0; i < rows; ++i) {
      const int64_t at = video_sample[static_cast<size_t>(i)] - d.starts[static_cast<size_t>(i)] -
                         o.highlight_samples / 2;
      const int64_t from = std::max<int64_t>(0, at),
                    to = std::min<int64_t>(length, at + o.highlight_samples);
      if (to > from) mark[i].narrow(0, from, to - from).fill_(1.0);
    }
    d.input = torch::stack({window, mark}, 1);
  } else {
    d.input = window.unsqueeze(1);
  }
  d.video_offset_m = torch::tensor(offset_m);
  return d;
}

DepthTarget parse_depth_target(const std::string& name) {
  if (name == "depth") return DepthTarget::kDepth;
  if (name == "arrival") return DepthTarget::kArrival;
  if (name == "onset") return DepthTarget::kOnset;
  throw_input_error("depth target", "'" + name + "' is not depth, arrival or onset");
}

std::string to_string(DepthTarget target) {
  switch (target) {
    case DepthTarget::kDepth:
      return "depth";
    case DepthTarget::kArrival:
      return "arrival";
    case DepthTarget::kOnset:
      return "onset";
  }
  return "?";
}

std::string to_json(const DepthModelOptions& o) {
  return json{{"regressor", json::parse(to_json(o.regressor))},
              {"object_features", o.object_features},
              {"object", {{"channels", o.object.channels}, {"features", o.object.features}}},
              {"target", to_string(o.target)},
              {"lead_samples", o.lead_samples},
              {"highlight_samples", o.highlight_samples},
              {"audio_rate_hz", o.audio_rate_hz},
              {"speed_of_sound_mps", o.speed_of_sound_mps}}
      .dump();
}

DepthModelOptions depth_model_options_from_json(const std::string& text) {
  try {
    const json j = json::parse(text);
    DepthModelOptions o;
    o.regressor = depth_regressor_options_from_json(j.at("regressor").dump());
    o.object_features = j.at("object_features");
    o.object.channels = j.at("object").at("channels").get<std::vector<int64_t>>();
    o.object.features = j.at("object").at("features");
    o.target = parse_depth_target(j.at("target"));
    o.lead_samples = j.at("lead_samples");
    o.highlight_samples = j.at("highlight_samples");
    o.audio_rate_hz = j.at("audio_rate_hz");
    o.speed_of_sound_mps = j.at("speed_of_sound_mps");
    return o;
  } catch (const json::exception& e) {
    throw_input_error("depth model", std::string("unreadable options (") + e.what() + ")");
  }
}

std::string variant_name(const DepthModelOptions& o) {
  const std::string base = o.target == DepthTarget::kOnset ? "indirect"
                           : o.regressor.highlight         ? "direct"
                                                           : "no-highlight";
  return o.object_features ? base + "+object" : base;
}

}  // namespace fbd::train
