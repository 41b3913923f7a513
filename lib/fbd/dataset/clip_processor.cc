#include "fbd/dataset/clip_processor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "fbd/audio/collision_labels.h"
#include "fbd/audio/impact_clip.h"
#include "fbd/clip/clip_chain.h"
#include "fbd/clip/pair_input.h"
#include "fbd/core/acoustics.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/core/time_base.h"
#include "fbd/dataset/chain_settings.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/truth.h"
#include "fbd/lidar/anchor_range.h"
#include "fbd/lidar/depth_map.h"
#include "fbd/vision/moving_region.h"
#include "fbd/vision/object_box.h"
#include "fbd/vision/video_events.h"

namespace fbd::dataset {
namespace fs = std::filesystem;

namespace {

std::vector<float> audio_slice(const io::AudioTrack& track, double t0_s, double length_s) {
  return audio::extract_clip(track, t0_s, length_s).samples;
}

void warn(ClipReport& rep, const std::string& what) {
  rep.warnings += (rep.warnings.empty() ? "" : "; ") + what;
}

// Mean IoU of our masks against the truth mask of `body` (the masks label
// each body index + 1) at the same frame times.
double truth_mask_iou(const fs::path& mask_file, const std::vector<double>& t,
                      const std::vector<cv::Mat>& masks, int body) {
  // Truth masks may come from other writers (h5py's default format).
  io::H5Store store = io::H5Store::open_read(mask_file, io::H5Checks::kAnyFormat);
  const std::vector<double> truth_t = store.read<double>("/t_s");
  const io::Dims d = store.dims("/mask");
  const int h = static_cast<int>(d[1]), w = static_cast<int>(d[2]);
  // The truth frame of each window frame (−1: none at that time).
  std::vector<int64_t> match(t.size(), -1);
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = -1;
  for (size_t i = 0; i < t.size(); ++i) {
    const auto it = std::min_element(truth_t.begin(), truth_t.end(), [&](double a, double b) {
      return std::abs(a - t[i]) < std::abs(b - t[i]);
    });
    if (it == truth_t.end() || std::abs(*it - t[i]) > 1e-4) continue;
    match[i] = it - truth_t.begin();
    lo = std::min(lo, match[i]), hi = std::max(hi, match[i]);
  }
  if (hi < 0) return -1.0;
  // Only the window's frames: the clip's whole mask stack is tens of MB.
  const auto rows = store.read_rows<uint8_t>("/mask", static_cast<uint64_t>(lo),
                                             static_cast<uint64_t>(hi - lo + 1));
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (match[i] < 0) continue;
    const size_t k = static_cast<size_t>(match[i] - lo);
    const cv::Mat labels(h, w, CV_8UC1,
                         const_cast<uint8_t*>(rows.data() + k * static_cast<size_t>(w) * h));
    const cv::Mat truth = labels == body + 1;
    const cv::Mat ours = masks[i].empty() ? cv::Mat::zeros(h, w, CV_8UC1) : masks[i];
    if (ours.size() != truth.size()) continue;
    if (cv::countNonZero(truth) == 0 && cv::countNonZero(ours) == 0) continue;
    sum += vision::mask_iou(ours, truth);
    ++n;
  }
  return n > 0 ? sum / n : -1.0;
}

// The distance to the collision: the LiDAR anchor when scanned, else the manifest's.
struct ClipDistance {
  double distance_m = 0;
  cv::Mat depth_map;  // at the full-frame downscale; empty without a scan
};

ClipDistance measure_distance(const io::ManifestEntry& entry, const io::Manifest& manifest,
                              const std::optional<io::Rig>& rig, const BuildConfig& c,
                              const io::CameraIntrinsics& camera, cv::Size full_size,
                              double full_scale, ClipReport& rep) {
  ClipDistance out;
  if (entry.lidar.empty()) {
    if (!entry.distance_m)
      throw_input_error(entry.clip_id, "has neither distance_m nor a LiDAR scan");
    out.distance_m = *entry.distance_m;
    rep.distance_source = "manifest";
    rep.manifest_distance_m = *entry.distance_m;
    return out;
  }
  if (!rig)
    throw_input_error(
        entry.clip_id,
        "has a LiDAR scan but no --rig was given (the LiDAR-to-camera extrinsic is needed)");
  const fs::path scan_path = manifest.resolve(entry.lidar);
  lidar::AnchorRangeOptions ao;
  ao.hint_azimuth_deg = entry.anchor_azimuth_deg;
  ao.hint_elevation_deg = entry.anchor_elevation_deg;
  if (entry.anchor_azimuth_deg && entry.anchor_elevation_deg)
    ao.selection = lidar::AnchorSelection::kHint;
  const io::PointCloud cloud = io::read_point_cloud(scan_path);
  lidar::AnchorRange ar;
  try {
    ar = lidar::estimate_anchor_range(cloud, *rig, ao);
  } catch (const Error& e) {
    throw_input_error(scan_path.string(), e.what());
  }
  out.distance_m = ar.ground_range_m;
  rep.distance_source = "lidar";
  rep.anchor_range_m = ar.range_m;
  rep.anchor_spread_m = ar.spread_m;
  if (ar.ambiguous) {
    log::warn(scan_path.string(), ": ambiguous anchor: ", ar.ambiguity_reason);
    warn(rep, "ambiguous anchor (" + ar.ambiguity_reason + ")");
  }
  if (entry.distance_m) {
    rep.manifest_distance_m = *entry.distance_m;
    const double diff = out.distance_m - *entry.distance_m;
    if (std::abs(diff) > c.max_distance_disagreement_m) {
      log::warn(entry.clip_id, ": LiDAR distance ", out.distance_m,
                " m differs from the manifest's ", *entry.distance_m, " m by ", diff, " m");
      warn(rep, "LiDAR and manifest distances differ by " + std::to_string(diff) + " m");
    }
  }
  io::CameraIntrinsics small = camera;
  small.width = full_size.width;
  small.height = full_size.height;
  small.fx_px *= full_scale, small.fy_px *= full_scale;
  small.cx_px = (camera.cx_px + 0.5) * full_scale - 0.5;
  small.cy_px = (camera.cy_px + 0.5) * full_scale - 0.5;
  out.depth_map = lidar::project_depth_map(cloud, *rig, small).depth_m;
  return out;
}

EventRow event_row(const std::string& clip_id, int window, const clip::RateTiming& r) {
  const vision::VideoEvent& e = *r.event();
  EventRow row;
  row.clip_id = clip_id;
  row.fps = r.fps;
  row.event = window;
  row.t_video_s = e.t_video_s;
  row.uncertainty_s = e.uncertainty_s;
  row.quality = vision::to_string(e.quality);
  row.frame_before = r.kept_frame_before();
  row.frame_after = r.kept_frame_after();
  row.track = vision::to_string(e.track);
  row.fit = vision::to_string(e.fit);
  row.flow_backend =
      e.track == vision::TrackSource::kFlow ? vision::to_string(e.flow_backend) : "none";
  return row;
}

// The window's frames as the store keeps them: a square crop around the
// object with its mask in every frame, and a downscale of the whole frame
// nearest the collision (the scene is static; one frame serves the depth map).
void add_frames(Sequence& s, const clip::ContactWindow& w, const BuildConfig& c,
                cv::Size full_size) {
  s.t_video_s = w.frames.t_s;
  s.crop_box = vision::square_crop(w.masks.union_box, w.frames.bgr[0].size(), c.crop_size);
  s.full_frame = static_cast<int>(w.frames.nearest_frame(w.prior.t_key_s()));
  cv::resize(w.frames.bgr[static_cast<size_t>(s.full_frame)], s.full, full_size, 0, 0,
             cv::INTER_AREA);
  s.crop = clip::crop_frames(w.frames.bgr, s.crop_box, c.crop_size);
  for (size_t k = 0; k < w.frames.size(); ++k) {
    cv::Mat mask;
    if (w.masks.masks[k].empty()) {
      mask = cv::Mat::zeros(c.crop_size, c.crop_size, CV_8UC1);
    } else {
      cv::resize(w.masks.masks[k](s.crop_box), mask, {c.crop_size, c.crop_size}, 0, 0,
                 cv::INTER_NEAREST);
      mask = mask > 0;
      mask /= 255;
    }
    s.crop_mask.push_back(mask);
  }
}

// The sequence's audio-visual pairs: valid ones around the impact frame with
// the impact clip, quiet-audio ones, and other-impact ones whose audio is
// attached when the store is assembled.
std::vector<Pair> make_pairs(const Sequence& s, const io::AudioTrack& track,
                             const std::vector<audio::ImpactOnset>& onsets, double onset_s,
                             const std::vector<float>& a_impact, const BuildConfig& c,
                             vision::OpticalFlow& flow) {
  std::vector<Pair> pairs;
  const uint64_t seed = mix_seed(c.seed, hash_text(s.id));
  const int n = c.pairs_per_sequence;
  const FrameTimeline timeline(s.t_video_s);
  const double fps_est = s.t_video_s.size() > 1 ? 1.0 / timeline.median_period_s() : 240.0;
  const int label_frame = static_cast<int>(timeline.nearest_frame(onset_s));
  const int half_span = std::max(3, static_cast<int>(std::lround(0.05 * fps_est)));
  const int frames = static_cast<int>(s.crop.size());
  auto make_pair = [&](int frame, PairKind kind) {
    clip::PairInput in = clip::make_pair_input(s.crop, static_cast<size_t>(frame), flow);
    Pair p;
    p.kind = kind;
    p.frame = frame;
    p.flow = in.flow;
    p.label = kind == PairKind::kValid ? 1 : 0;
    p.mask = kind == PairKind::kValid ? s.crop_mask[static_cast<size_t>(frame)].clone()
                                      : cv::Mat::zeros(c.crop_size, c.crop_size, CV_8UC1);
    return p;
  };
  for (int f : sample_pair_frames(frames, label_frame, half_span, n, seed)) {
    Pair p = make_pair(f, PairKind::kValid);
    p.audio = a_impact;
    pairs.push_back(std::move(p));
  }
  std::vector<double> all_onsets;
  for (const auto& o : onsets) all_onsets.push_back(o.t_onset_s);
  const auto quiet =
      audio::sample_quiet_clips(track, all_onsets, n / 2, c.impact_clip_s, 0.05, seed + 1);
  const auto other_frames = sample_pair_frames(frames, label_frame, frames, n, seed + 2);
  for (size_t i = 0; i < quiet.size(); ++i) {
    Pair p = make_pair(other_frames[i], PairKind::kQuietAudio);
    p.audio = audio_slice(track, quiet[i], c.impact_clip_s);
    pairs.push_back(std::move(p));
  }
  for (size_t i = quiet.size(); i < static_cast<size_t>(n); ++i)
    pairs.push_back(make_pair(other_frames[i], PairKind::kOtherImpact));
  return pairs;
}

}  // namespace

ClipProcessor::ClipProcessor(const BuildConfig& config, const io::Manifest& manifest,
                             std::optional<io::Rig> rig, LabelOverrides labels, BoxOverrides boxes)
    : config_(config),
      choices_(parse_choices(config)),
      manifest_(manifest),
      rig_(std::move(rig)),
      labels_(std::move(labels)),
      boxes_(std::move(boxes)) {}

ProcessedClip ClipProcessor::process(const io::ManifestEntry& entry, Split split) const {
  const BuildConfig& c = config_;
  ProcessedClip out;
  ClipReport& rep = out.report;
  rep.clip_id = entry.clip_id;
  rep.material = entry.material;
  rep.motion = entry.motion;
  const fs::path video = manifest_.resolve(entry.video);
  io::MediaReader reader(video);
  if (!reader.has_audio())
    throw_input_error(video.string(), "has no audio stream (the collision sound is needed)");
  const io::MediaInfo& info = reader.info();
  const io::AudioTrack track = reader.read_audio(c.audio_rate_hz);
  const int width = info.video->width, height = info.video->height;

  // Camera: the rig's description of this clip, or a phone default.
  io::CameraIntrinsics camera =
      io::default_intrinsics(width, height, rig_ ? rig_->hfov_deg : c.hfov_deg);
  rep.camera = "default";
  if (rig_ && !rig_->cameras.empty()) {
    camera = rig_->camera_for(entry.clip_id);
    rep.camera = camera.name;
    if (camera.width != width || camera.height != height)
      throw_input_error(video.string(), "is " + std::to_string(width) + "x" +
                                            std::to_string(height) + " but the rig's camera '" +
                                            camera.name + "' is " + std::to_string(camera.width) +
                                            "x" + std::to_string(camera.height));
  }

  const double full_scale = static_cast<double>(c.full_width) / width;
  const cv::Size full_size(c.full_width,
                           std::max(2, static_cast<int>(std::lround(height * full_scale / 2)) * 2));
  const ClipDistance distance =
      measure_distance(entry, manifest_, rig_, c, camera, full_size, full_scale, rep);
  rep.distance_m = distance.distance_m;

  // The clip chain with the distance as its prior. Hand labels, when given
  // for this clip, replace the detected onsets; hand boxes confine the masks.
  clip::ClipChainOptions co = chain_options(c, choices_, camera, distance.distance_m,
                                            speed_of_sound_mps(rig_ ? rig_->temperature_c : 20.0));
  const auto manual = labels_.find(entry.clip_id);
  if (manual != labels_.end()) {
    std::vector<audio::ImpactOnset> given;
    for (const CollisionLabel& l : manual->second) {
      audio::ImpactOnset o;
      o.t_onset_s = o.t_peak_s = l.t_onset_s;
      o.strength_db = 100;
      o.confidence = 1;
      given.push_back(o);
    }
    co.given_onsets = given;
    warn(rep, "hand-labelled onsets");
  }
  std::shared_ptr<const clip::MaskSource> masks = std::make_shared<clip::AutomaticMasks>();
  if (const auto hand = boxes_.find(entry.clip_id); hand != boxes_.end()) {
    masks = std::make_shared<clip::BoxedMasks>(masks, hand->second);
    warn(rep, "hand-drawn boxes");
  }

  const fs::path truth_path = manifest_.path.parent_path() / "truth" / (entry.clip_id + ".json");
  std::optional<io::ClipTruth> truth;
  if (fs::exists(truth_path)) truth = io::read_truth(truth_path);
  if (c.oracle_video_time && !truth)
    throw_input_error(truth_path.string(),
                      "no truth file for --oracle-video-time (only simulated datasets have one)");

  auto flow = vision::make_optical_flow(co.timing.events.flow);
  double iou_sum = 0;
  int iou_n = 0;
  // One stored sequence per window, made as each window is timed.
  auto add_sequence = [&](clip::ContactWindow&& w, const clip::ClipChainResult& chain) {
    const int g = w.group_index;
    const double onset = w.impact.t_onset_s();
    const double t_contact_est = w.prior.t_key_s();
    Sequence s;
    s.clip_id = entry.clip_id;
    s.window_index = g;
    s.id = chain.groups == 1 ? entry.clip_id : entry.clip_id + "_" + std::to_string(g);
    s.split = split;
    s.entry = entry;
    s.distance_m = distance.distance_m;
    s.distance_source = rep.distance_source;
    s.anchor_range_m = rep.anchor_range_m;
    s.anchor_spread_m = rep.anchor_spread_m;
    s.device_fps = info.video->nominal_frame_rate.to_double() / info.time_mapping.video_scale;
    s.source_width = width;
    s.source_height = height;
    s.rotation_deg = info.video->rotation_deg;
    s.time_mapping = info.time_mapping.description;
    for (const auto& o : w.impact.onsets) s.onsets_s.push_back(o.t_onset_s);
    add_frames(s, w, c, full_size);
    s.collision_label = audio::collision_frame_labels(s.t_video_s, s.onsets_s);
    s.depth_map = distance.depth_map;

    // Frame-rate variants and the collision time in each.
    for (const clip::RateTiming& r : w.rates) {
      s.fps_frames[r.fps] = r.kept;
      if (r.event()) {
        s.events.push_back(event_row(entry.clip_id, g, r));
        if (!c.oracle_video_time) s.video_time_s[r.fps] = r.event()->t_video_s;
      } else {
        log::debug(s.id, ": no video event at ", r.fps, " fps: ", r.choice.reason);
      }
    }
    s.video_time_source =
        c.oracle_video_time ? VideoTimeSource::kOracle : VideoTimeSource::kDetected;
    if (manual != labels_.end()) {
      for (const CollisionLabel& l : manual->second)
        if (l.t_video_s && std::abs(l.t_onset_s - onset) < c.min_window_gap_s) {
          for (int fps : c.fps_variants) s.video_time_s[fps] = *l.t_video_s;
          s.video_time_source = VideoTimeSource::kManual;
        }
    }
    if (c.oracle_video_time && s.video_time_source != VideoTimeSource::kManual) {
      // The main object's contact nearest to the estimate from the sound.
      const io::TruthEvent* best = nullptr;
      for (const auto& e : truth->events)
        if (e.body == 0 && (!best || std::abs(e.t_contact_s - t_contact_est) <
                                         std::abs(best->t_contact_s - t_contact_est)))
          best = &e;
      if (best)
        for (int fps : c.fps_variants) s.video_time_s[fps] = best->t_contact_s;
    }

    // Audio: the window plus the flight time of the farthest sound, so every
    // depth clip and A_impact lies inside.
    const double t0 = w.span.t0_s, t1 = w.span.t1_s;
    s.audio_rate_hz = track.sample_rate_hz;
    s.audio_t0_s = t0;
    s.audio = audio_slice(
        track, t0, (t1 - t0) + distance.distance_m / co.speed_of_sound_mps + c.depth_clip_s + 0.05);
    const std::vector<float> a_impact =
        audio_slice(track, onset - c.impact_lead_s, c.impact_clip_s);
    s.a_impact_t0_s = onset - c.impact_lead_s;
    s.t_collision_est_s = t_contact_est;

    std::vector<Pair> pairs = make_pairs(s, track, chain.onsets, onset, a_impact, c, *flow);

    if (truth && !truth->mask_file.empty()) {
      const fs::path mask_file = truth_path.parent_path() / truth->mask_file;
      if (fs::exists(mask_file)) {
        // Against the body whose sound made this window, not every body.
        const io::TruthEvent* heard = nullptr;
        for (const auto& e : truth->events)
          if (e.audible && (!heard || std::abs(e.t_audio_arrival_s - onset) <
                                          std::abs(heard->t_audio_arrival_s - onset)))
            heard = &e;
        s.mask_iou = truth_mask_iou(mask_file, s.t_video_s, w.masks.masks, heard ? heard->body : 0);
        if (s.mask_iou >= 0) iou_sum += s.mask_iou, ++iou_n;
      }
    }
    rep.windows += (rep.windows.empty() ? "" : ";") + std::to_string(t0) + "-" + std::to_string(t1);
    out.sequences.push_back(std::move(s));
    out.pairs.push_back(std::move(pairs));
    out.a_impact.push_back(a_impact);
  };
  const clip::ClipChainResult chain =
      clip::run_clip_chain(reader, track, *masks, *flow, co, add_sequence);
  rep.onsets = static_cast<int>(chain.onsets.size());
  if (chain.onsets.empty()) throw_input_error(video.string(), "no impact sound found in the audio");
  for (const auto& w : chain.warnings) warn(rep, w);
  rep.sequences = static_cast<int>(out.sequences.size());
  rep.mask_iou = iou_n > 0 ? iou_sum / iou_n : -1;
  if (out.sequences.empty())
    throw_input_error(video.string(), "no usable collision window (" + rep.warnings + ")");
  return out;
}

}  // namespace fbd::dataset
