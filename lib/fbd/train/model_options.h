#pragma once
// A network's options from the training config, and to and from the JSON a
// model file carries, so evaluation rebuilds the network a run trained.
#include <string>
#include <vector>

#include "fbd/models/audio_encoder.h"
#include "fbd/models/depth_regressor.h"
#include "fbd/models/mavnet.h"
#include "fbd/models/monodepth.h"
#include "fbd/models/object_encoder.h"
#include "fbd/train/train_config.h"

namespace fbd::train {

models::AudioEncoderOptions audio_encoder_options(const TrainConfig& config, double audio_rate_hz,
                                                  int64_t object_classes);
models::MavNetOptions mavnet_options(const TrainConfig& config, double audio_rate_hz);

std::string to_json(const models::AudioEncoderOptions& options);
models::AudioEncoderOptions audio_encoder_options_from_json(const std::string& json);
std::string to_json(const models::MavNetOptions& options);
models::MavNetOptions mavnet_options_from_json(const std::string& json);
std::string to_json(const models::DepthRegressorOptions& options);
models::DepthRegressorOptions depth_regressor_options_from_json(const std::string& json);
std::string to_json(const models::MonodepthOptions& options);
models::MonodepthOptions monodepth_options_from_json(const std::string& json);

}  // namespace fbd::train
