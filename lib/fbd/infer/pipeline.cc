#include "fbd/infer/pipeline.h"

#include <set>

#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"
#include "fbd/core/stopwatch.h"

namespace fbd::infer {
namespace {

// The object's box nearest the contact: where a reader looks for it.
cv::Rect box_near(const vision::MovingRegion& masks, const clip::FrameWindow& frames, double t_s) {
  cv::Rect best;
  double best_dt = 1e30;
  for (size_t k = 0; k < frames.size() && k < masks.boxes.size(); ++k) {
    if (masks.boxes[k].empty()) continue;
    const double dt = std::abs(frames.t_s[k] - t_s);
    if (dt < best_dt) best = masks.boxes[k], best_dt = dt;
  }
  return best;
}

}  // namespace

std::string to_string(MaskMethod m) {
  return m == MaskMethod::kMavnet ? "mavnet" : "automatic";
}

MaskMethod parse_mask_method(const std::string& name) {
  if (name == "mavnet") return MaskMethod::kMavnet;
  if (name == "automatic") return MaskMethod::kAutomatic;
  throw_input_error("--masks", "'" + name + "' is not mavnet or automatic");
}

StageSeconds& StageSeconds::operator+=(const StageSeconds& o) {
  audio += o.audio;
  chain += o.chain;
  impacts += o.impacts;
  decode += o.decode;
  masks += o.masks;
  timing += o.timing;
  depth += o.depth;
  return *this;
}

Pipeline::Pipeline(PipelineOptions options, std::shared_ptr<const CorrespondenceNet> net,
                   std::vector<std::shared_ptr<const DepthEstimator>> depth)
    : options_(std::move(options)), net_(std::move(net)), depth_(std::move(depth)) {
  std::set<std::string> variants;
  for (const auto& d : depth_)
    if (!d || !variants.insert(d->variant()).second)
      throw_input_error(
          d ? d->path().string() : "depth model",
          d ? "another depth model of the variant '" + d->variant() + "' is given" : "is missing");
  if (options_.chain.distance_m)
    throw_internal_error("inference", "the pipeline must not be given a distance");
  if (!options_.mask_source && options_.masks == MaskMethod::kMavnet && !net_)
    throw_input_error("--masks", "mavnet masks need a MAVNet model");
}

audio::FirstArrival Pipeline::first_arrival(const io::AudioTrack& track,
                                            const audio::ImpactOnset& onset,
                                            const std::vector<audio::ImpactOnset>& onsets) const {
  // The noise part must not reach back into an earlier sound.
  double earliest_s = -1e300;
  for (const audio::ImpactOnset& o : onsets)
    if (o.t_onset_s < onset.t_onset_s - 1e-9) earliest_s = std::max(earliest_s, o.t_peak_s + 0.005);
  // Picked in the band the onset was found in: a thump found below the
  // fixed high-pass has little above it, and one found in an octave band
  // alone lies inside a louder sound outside that band.
  audio::FirstArrivalOptions arrival = options_.arrival;
  arrival.highpass_hz = onset.highpass_hz;
  arrival.lowpass_hz = onset.band_high_hz;
  audio::FirstArrival a = audio::pick_first_arrival(track, onset, earliest_s, arrival);
  // A band this narrow resolves times no finer than a quarter period of its
  // lower edge, whatever the split's own spread says.
  if (onset.band_high_hz > 0 && onset.highpass_hz > 0)
    a.uncertainty_s = std::max(a.uncertainty_s, 0.25 / onset.highpass_hz);
  return a;
}

RecordingEstimate Pipeline::run(io::MediaReader& reader, const io::AudioTrack& track,
                                std::shared_ptr<SegmentationCache> segmentations) const {
  RecordingEstimate out;
  if (!segmentations) segmentations = std::make_shared<SegmentationCache>(options_.mavnet.proposal);
  std::shared_ptr<const clip::MaskSource> masks;
  MavnetMasks* mavnet = nullptr;
  if (options_.mask_source) {
    masks = options_.mask_source;
  } else if (options_.masks == MaskMethod::kMavnet) {
    auto m = std::make_shared<MavnetMasks>(net_, track, options_.mavnet, segmentations);
    mavnet = m.get();
    masks = m;
  } else {
    masks = std::make_shared<CachedAutomaticMasks>(segmentations);
  }
  auto flow = vision::make_optical_flow(options_.chain.timing.events.flow);
  const auto chain_start = Clock::now();
  double depth_s = 0;

  auto on_window = [&](clip::ContactWindow&& w, const clip::ClipChainResult& chain) {
    EventEstimate e;
    e.group = w.group_index;
    e.t_onset_s = w.impact.t_onset_s();
    e.arrival = first_arrival(track, w.impact.key(), chain.onsets);
    e.onset_band_high_hz = w.impact.key().band_high_hz;
    for (const auto& o : w.impact.onsets) e.onsets_s.push_back(o.t_onset_s);
    e.has_mask = w.masks.found_frames > 0;
    if (mavnet) {
      // The window's own entry: the first logged for this onset (wider
      // windows at low rates come after it).
      for (const WindowCorrespondence& c : mavnet->log())
        if (c.t_onset_s == e.t_onset_s) {
          for (float p : c.pair_probability)
            e.pair_probability = std::max(e.pair_probability, static_cast<double>(p));
          if (!e.has_mask) e.mask_reason = c.reason;
          break;
        }
    } else if (!e.has_mask) {
      e.mask_reason = "no moving object found";
    }
    e.box = box_near(w.masks, w.frames, w.prior.t_key_s());
    e.trace = trace_object(w.frames.t_s, w.masks);
    // A frame of the rate's search as a time, when it lies in the window.
    auto kept_time = [&](const clip::RateTiming& r, int kept) -> std::optional<double> {
      if (kept < 0 || kept >= static_cast<int>(r.kept.size())) return std::nullopt;
      return w.frames.t_s[static_cast<size_t>(r.kept[static_cast<size_t>(kept)])];
    };
    for (const clip::RateTiming& r : w.rates) {
      RateEstimate re;
      re.fps = r.fps;
      if (const vision::VideoEvent* ev = r.event()) {
        re.t_video_s = ev->t_video_s;
        re.uncertainty_s = ev->uncertainty_s;
        re.quality = vision::to_string(ev->quality);
        ContactSplit split;
        split.fps = r.fps;
        split.t_video_s = ev->t_video_s;
        split.t_frame_before_s = kept_time(r, r.kept_frame_before());
        split.t_frame_after_s = kept_time(r, r.kept_frame_after());
        split.fit = ev->fit;
        split.track = ev->track;
        re.split = split;
        e.box = box_near(w.masks, w.frames, ev->t_video_s);
        re.depth_physics_m = options_.chain.speed_of_sound_mps *
                             (e.arrival.t_arrival_s - ev->t_video_s - options_.av_offset_s);
        const auto t = Clock::now();
        for (const auto& d : depth_)
          re.learned_depth_m[d->variant()] = d->depth_m(track, ev->t_video_s);
        depth_s += seconds_since(t);
      } else {
        re.reason = r.result.found() ? r.choice.reason : r.result.reason;
        if (re.reason.empty()) re.reason = "no contact found";
      }
      e.rates.push_back(std::move(re));
    }
    out.events.push_back(std::move(e));
  };
  const clip::ClipChainResult chain =
      clip::run_clip_chain(reader, track, *masks, *flow, options_.chain, on_window);
  out.onsets = chain.onsets;
  out.groups = chain.groups;
  out.warnings = chain.warnings;
  out.seconds.chain = seconds_since(chain_start) - depth_s;
  out.seconds.depth = depth_s;
  out.seconds.impacts = chain.seconds.impacts;
  out.seconds.decode = chain.seconds.decode;
  out.seconds.masks = chain.seconds.masks;
  out.seconds.timing = chain.seconds.timing;
  return out;
}

}  // namespace fbd::infer
