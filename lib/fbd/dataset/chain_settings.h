#pragma once
// The build settings as the clip chain's options, and a store's settings
// read back from the config text it carries: inference runs a store's test
// recordings through the chain with exactly the settings that built it, with
// no distance.
#include <optional>
#include <string>

#include "fbd/clip/clip_chain.h"
#include "fbd/dataset/build_config.h"
#include "fbd/io/rig.h"

namespace fbd::dataset {

// With a distance it is the prior (the builder); without one, only the
// largest plausible distance bounds the contact.
clip::ClipChainOptions chain_options(const BuildConfig& config, const BuildChoices& choices,
                                     const io::CameraIntrinsics& camera,
                                     std::optional<double> distance_m, double speed_mps);

// The `config` attribute of a store (fbd-build-dataset's settings as
// "key = value" lines) → BuildConfig. Keys it does not hold keep their
// defaults. Throws fbd::Error (input) naming `subject` for text that does
// not parse or a value of the wrong type.
BuildConfig read_build_config(const std::string& config_text, const std::string& subject);

}  // namespace fbd::dataset
