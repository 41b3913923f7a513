#pragma once
// One recording to depths, with nothing known about its distance: the clip
// chain (impacts → a prior that bounds the contact by the largest plausible
// distance → window → masks → contact time per rate → event choice) with
// MAVNet's or the automatic masks, then per rate the learned depth (the
// regressor with the highlight at the video contact) and the physics depth
// (speed of sound × the delay from the contact to the onset, less the
// device's audio–video offset). fbd-eval and fbd-measure both run this.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fbd/audio/first_arrival.h"
#include "fbd/clip/clip_chain.h"
#include "fbd/infer/correspondence_net.h"
#include "fbd/infer/depth_estimator.h"
#include "fbd/infer/mavnet_masks.h"
#include "fbd/infer/object_trace.h"
#include "fbd/infer/segmentation_cache.h"
#include "fbd/io/media_reader.h"

namespace fbd::infer {

enum class MaskMethod { kMavnet, kAutomatic };
std::string to_string(MaskMethod m);
MaskMethod parse_mask_method(const std::string& name);  // mavnet, automatic

struct PipelineOptions {
  clip::ClipChainOptions chain;  // its distance_m must stay empty
  MaskMethod masks = MaskMethod::kMavnet;
  MavnetMaskOptions mavnet;
  double av_offset_s = 0;  // physics: the audio track runs late by this
  // Masks from this source instead of the method's (the evaluation's truth
  // masks, clip::TruthMasks); `masks` then says nothing.
  std::shared_ptr<const clip::MaskSource> mask_source;
  // Physics: the group's onset refined to its first arrival, in the band
  // the onset was found in (its highpass_hz, not this one's).
  audio::FirstArrivalOptions arrival;
};

struct RateEstimate {
  int fps = 0;
  std::optional<double> t_video_s;  // the chosen contact
  double uncertainty_s = 0;
  std::string quality;                            // good, fair, poor
  std::map<std::string, double> learned_depth_m;  // by the depth model's variant
  std::optional<double> depth_physics_m;          // from the first arrival
  std::string reason;                             // why there is no contact time
  std::optional<ContactSplit> split;              // with t_video_s: for the drawings
};

struct EventEstimate {
  int group = 0;                // among the recording's impact groups
  double t_onset_s = 0;         // the group's loudest onset (the detector's, millisecond-level)
  audio::FirstArrival arrival;  // that onset's first arrival, to the sample (physics)
  // The loudest onset was heard in one octave band alone, up to this
  // frequency (0: in the whole band): its arrival is placed more coarsely.
  double onset_band_high_hz = 0;
  std::vector<double> onsets_s;
  bool has_mask = false;         // the mask source found the object
  std::string mask_reason;       // why not
  double pair_probability = -1;  // MAVNet's best frame (−1 with automatic masks)
  cv::Rect box;  // the object's box around the contact (source pixels), empty when unknown
  std::vector<RateEstimate> rates;  // in the order of PipelineOptions::chain.fps
  ObjectTrace trace;                // the object in the window's frames (source rate)
};

// Seconds spent per stage, summed over recordings.
struct StageSeconds {
  double audio = 0;    // reading the recording's audio (the caller's)
  double chain = 0;    // the whole clip chain (impacts, decode, masks, timing)
  double impacts = 0;  // inside the chain: the onsets in the audio
  double decode = 0;   // inside the chain: the windows' frames
  double masks = 0;    // inside the chain: the mask source (MAVNet with its proposal)
  double timing = 0;   // inside the chain: the contact time at every rate
  double depth = 0;    // the regressor
  StageSeconds& operator+=(const StageSeconds& o);
};

struct RecordingEstimate {
  std::vector<audio::ImpactOnset> onsets;  // every candidate
  int groups = 0;
  std::vector<EventEstimate> events;  // one per impact group with a usable window
  std::vector<std::string> warnings;
  StageSeconds seconds;
};

class Pipeline {
 public:
  // `net` is required for MaskMethod::kMavnet; each of `depth` gives a
  // learned depth at every contact (none: only the physics depth). Throws
  // fbd::Error (input) for bad options (a distance in the chain options
  // among them: inference never knows one) or two models of one variant.
  Pipeline(PipelineOptions options, std::shared_ptr<const CorrespondenceNet> net,
           std::vector<std::shared_ptr<const DepthEstimator>> depth);
  // `track` is the recording's audio at the depth model's rate. Runs of
  // several pipelines over one recording can share its `segmentations`
  // (made with PipelineOptions::mavnet.proposal); without, each run makes its own.
  RecordingEstimate run(io::MediaReader& reader, const io::AudioTrack& track,
                        std::shared_ptr<SegmentationCache> segmentations = nullptr) const;
  const PipelineOptions& options() const { return options_; }

 private:
  audio::FirstArrival first_arrival(const io::AudioTrack& track, const audio::ImpactOnset& onset,
                                    const std::vector<audio::ImpactOnset>& onsets) const;
  PipelineOptions options_;
  std::shared_ptr<const CorrespondenceNet> net_;
  std::vector<std::shared_ptr<const DepthEstimator>> depth_;
};

}  // namespace fbd::infer
