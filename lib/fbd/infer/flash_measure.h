#pragma once
// Flash events in one recording (lightning, fireworks, an explosion, a
// starter pistol): each flash seen in the video (vision/flash_event.h)
// paired with the bang heard min_distance_m / v to max_distance_m / v
// later (audio/bang_search.h); depth = v · (t_bang − t_flash − offset).
#include <optional>
#include <string>
#include <vector>

#include "fbd/audio/bang_search.h"
#include "fbd/io/media_reader.h"
#include "fbd/vision/flash_event.h"

namespace fbd::infer {

struct FlashMeasureOptions {
  double min_distance_m = 20, max_distance_m = 10000;
  double speed_of_sound_mps = 343;
  double av_offset_s = 0, av_offset_spread_s = 0;  // the audio track runs late by this
  // Bangs heard in this window only.
  double t0_s = io::MediaReader::kStart, t1_s = io::MediaReader::kEnd;
  vision::FlashOptions flash;
  audio::BangSearchOptions bang;
};

struct FlashPair {
  int index = 0;  // the flash, in time order
  vision::Flash flash;
  std::optional<audio::Bang> bang;
  std::optional<double> depth_m;
  double uncertainty_m = 0;  // v · √(σ_flash² + σ_bang² + σ_offset²)
  std::string quality;       // good, fair, poor: from the flash's and the bang's SNR
  std::string reason;        // why there is no depth
};

struct FlashMeasurement {
  int frames = 0;
  std::vector<FlashPair> pairs;  // one per flash
  std::string reason;            // no flash at all: why
};

// Decodes the video once (each frame reduced to a grid of luminances as
// it arrives) and searches `track` after each flash; each bang serves one
// flash, the flashes taken in time order.
FlashMeasurement measure_flashes(io::MediaReader& reader, const io::AudioTrack& track,
                                 const FlashMeasureOptions& options);

}  // namespace fbd::infer
