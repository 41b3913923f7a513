#include "fbd/train/model_options.h"

#include <nlohmann/json.hpp>

#include "fbd/core/error.h"

namespace fbd::train {

using nlohmann::json;

models::AudioEncoderOptions audio_encoder_options(const TrainConfig& c, double audio_rate_hz,
                                                  int64_t object_classes) {
  models::AudioEncoderOptions o;
  o.log_mel.sample_rate_hz = audio_rate_hz;
  o.log_mel.n_fft = c.n_fft;
  o.log_mel.hop_samples = c.hop_samples;
  o.log_mel.n_mels = c.n_mels;
  o.log_mel.f_max_hz = audio_rate_hz / 2;
  o.resnet.base_width = c.audio_base_width;
  o.embedding_dim = c.audio_embedding_dim;
  o.object_classes = object_classes;
  return o;
}

models::MavNetOptions mavnet_options(const TrainConfig& c, double audio_rate_hz) {
  models::MavNetOptions o;
  o.down_channels.assign(c.down_channels.begin(), c.down_channels.end());
  // The up path mirrors the down path and ends in the one-channel mask.
  o.up_channels.assign(c.down_channels.rbegin(), c.down_channels.rend());
  o.up_channels.back() = 1;
  o.audio = audio_encoder_options(c, audio_rate_hz, 0);
  return o;
}

namespace {

json audio_json(const models::AudioEncoderOptions& o) {
  return {{"sample_rate_hz", o.log_mel.sample_rate_hz},
          {"n_fft", o.log_mel.n_fft},
          {"hop_samples", o.log_mel.hop_samples},
          {"n_mels", o.log_mel.n_mels},
          {"f_min_hz", o.log_mel.f_min_hz},
          {"f_max_hz", o.log_mel.f_max_hz},
          {"log_eps", o.log_mel.log_eps},
          {"base_width", o.resnet.base_width},
          {"embedding_dim", o.embedding_dim},
          {"material_classes", o.material_classes},
          {"object_classes", o.object_classes}};
}

models::AudioEncoderOptions audio_from(const json& j) {
  models::AudioEncoderOptions o;
  o.log_mel.sample_rate_hz = j.at("sample_rate_hz");
  o.log_mel.n_fft = j.at("n_fft");
  o.log_mel.hop_samples = j.at("hop_samples");
  o.log_mel.n_mels = j.at("n_mels");
  o.log_mel.f_min_hz = j.at("f_min_hz");
  o.log_mel.f_max_hz = j.at("f_max_hz");
  o.log_mel.log_eps = j.at("log_eps");
  o.resnet.base_width = j.at("base_width");
  o.embedding_dim = j.at("embedding_dim");
  o.material_classes = j.at("material_classes");
  o.object_classes = j.at("object_classes");
  return o;
}

template <typename F>
auto parse(const std::string& text, const char* what, F f) {
  try {
    return f(json::parse(text));
  } catch (const json::exception& e) {
    throw_input_error(what, std::string("unreadable network options (") + e.what() + ")");
  }
}

}  // namespace

std::string to_json(const models::AudioEncoderOptions& o) {
  return audio_json(o).dump();
}

models::AudioEncoderOptions audio_encoder_options_from_json(const std::string& text) {
  return parse(text, "audio encoder", audio_from);
}

std::string to_json(const models::MavNetOptions& o) {
  return json{{"input_channels", o.input_channels},
              {"down_channels", o.down_channels},
              {"up_channels", o.up_channels},
              {"label_head_channels", o.label_head_channels},
              {"audio", audio_json(o.audio)}}
      .dump();
}

models::MavNetOptions mavnet_options_from_json(const std::string& text) {
  return parse(text, "MAVNet", [](const json& j) {
    models::MavNetOptions o;
    o.input_channels = j.at("input_channels");
    o.down_channels = j.at("down_channels").get<std::vector<int64_t>>();
    o.up_channels = j.at("up_channels").get<std::vector<int64_t>>();
    o.label_head_channels = j.at("label_head_channels").get<std::vector<int64_t>>();
    o.audio = audio_from(j.at("audio"));
    return o;
  });
}

std::string to_json(const models::DepthRegressorOptions& o) {
  return json{
      {"input_samples", o.input_samples},
      {"highlight", o.highlight},
      {"encoder_channels", o.encoder_channels},
      {"encoder_window_samples", o.encoder_window_samples},
      {"encoder_stride_samples", o.encoder_stride_samples},
      {"residual_channels", o.residual_channels},
      {"residual_blocks", o.residual_blocks},
      {"stem_stride", o.stem_stride},
      {"object_features", o.object_features},
      {"pooling", o.pooling == models::DepthRegressorOptions::Pooling::kTime ? "time" : "mean"},
      {"output_offset", o.output_offset},
      {"output_scale", o.output_scale}}
      .dump();
}

models::DepthRegressorOptions depth_regressor_options_from_json(const std::string& text) {
  return parse(text, "depth regressor", [](const json& j) {
    models::DepthRegressorOptions o;
    o.input_samples = j.at("input_samples");
    o.highlight = j.at("highlight");
    o.encoder_channels = j.at("encoder_channels");
    o.encoder_window_samples = j.at("encoder_window_samples");
    o.encoder_stride_samples = j.at("encoder_stride_samples");
    o.residual_channels = j.at("residual_channels");
    o.residual_blocks = j.at("residual_blocks");
    o.stem_stride = j.at("stem_stride");
    o.object_features = j.at("object_features");
    o.pooling = j.at("pooling") == "time" ? models::DepthRegressorOptions::Pooling::kTime
                                          : models::DepthRegressorOptions::Pooling::kMean;
    o.output_offset = j.at("output_offset");
    o.output_scale = j.at("output_scale");
    return o;
  });
}

std::string to_json(const models::MonodepthOptions& o) {
  return json{{"encoder_base_width", o.encoder_base_width},
              {"decoder_channels", o.decoder_channels},
              {"scales", o.scales},
              {"min_depth_m", o.min_depth_m},
              {"max_depth_m", o.max_depth_m}}
      .dump();
}

models::MonodepthOptions monodepth_options_from_json(const std::string& text) {
  return parse(text, "Monodepth2", [](const json& j) {
    models::MonodepthOptions o;
    o.encoder_base_width = j.at("encoder_base_width");
    o.decoder_channels = j.at("decoder_channels").get<std::vector<int64_t>>();
    o.scales = j.at("scales");
    o.min_depth_m = j.at("min_depth_m");
    o.max_depth_m = j.at("max_depth_m");
    return o;
  });
}

}  // namespace fbd::train
