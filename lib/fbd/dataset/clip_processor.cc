#include "fbd/dataset/clip_processor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/audio/collision_labels.h"
#include "fbd/audio/impact_clip.h"
#include "fbd/audio/onset_detector.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/time_base.h"
#include "fbd/dataset/decimation.h"
#include "fbd/dataset/moving_region.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/media_reader.h"
#include "fbd/lidar/anchor_range.h"
#include "fbd/lidar/depth_map.h"
#include "fbd/sim/propagation.h"
#include "fbd/sim/truth.h"
#include "fbd/vision/video_events.h"

namespace fbd::dataset {
namespace fs = std::filesystem;

namespace {

uint64_t mix(uint64_t a, uint64_t b) {
  uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  x ^= x >> 31;
  return x * 0xBF58476D1CE4E5B9ull;
}
uint64_t hash_id(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::vector<float> audio_slice(const io::AudioTrack& track, double t0_s, double length_s) {
  return audio::extract_clip(track, t0_s, length_s).samples;
}

// Onset groups: one sequence per group of impacts closer than min_gap.
std::vector<std::vector<audio::ImpactOnset>> group_onsets(std::vector<audio::ImpactOnset> onsets,
                                                          double min_gap_s, int max_groups) {
  std::vector<std::vector<audio::ImpactOnset>> groups;
  if (onsets.empty()) return groups;
  double strongest = 0;
  for (const auto& o : onsets) strongest = std::max(strongest, o.strength_db);
  // Keep impacts within 12 dB of the loudest one: the collision the recording is of.
  onsets.erase(std::remove_if(onsets.begin(), onsets.end(),
                              [&](const auto& o) { return o.strength_db < strongest - 12.0; }),
               onsets.end());
  std::sort(onsets.begin(), onsets.end(),
            [](auto& a, auto& b) { return a.t_onset_s < b.t_onset_s; });
  for (const auto& o : onsets) {
    if (!groups.empty() && o.t_onset_s - groups.back().back().t_onset_s < min_gap_s)
      groups.back().push_back(o);
    else
      groups.push_back({o});
  }
  // Loudest groups first, at most max_groups, then back in time order.
  std::stable_sort(groups.begin(), groups.end(),
                   [](auto& a, auto& b) { return a.front().strength_db > b.front().strength_db; });
  if (static_cast<int>(groups.size()) > max_groups) groups.resize(static_cast<size_t>(max_groups));
  std::sort(groups.begin(), groups.end(),
            [](auto& a, auto& b) { return a.front().t_onset_s < b.front().t_onset_s; });
  return groups;
}

cv::Rect square_crop(const cv::Rect& object, cv::Size frame, int min_side) {
  int side =
      std::max(min_side, static_cast<int>(std::ceil(1.25 * std::max(object.width, object.height))));
  side = std::min({side, frame.width, frame.height});
  cv::Point c = object.area() > 0 ? (object.tl() + object.br()) / 2
                                  : cv::Point(frame.width / 2, frame.height / 2);
  int x = std::clamp(c.x - side / 2, 0, frame.width - side);
  int y = std::clamp(c.y - side / 2, 0, frame.height - side);
  return {x, y, side, side};
}

// Mean IoU of our masks against the simulator's truth masks at the same frame times.
double truth_mask_iou(const fs::path& mask_file, const std::vector<double>& t,
                      const std::vector<cv::Mat>& masks) {
  io::H5Store store = io::H5Store::open_read(mask_file);
  io::Dims dims;
  const std::vector<double> truth_t = store.read<double>("/t_s");
  const io::Dims d = store.dims("/mask");
  const auto all = store.read<uint8_t>("/mask", &dims);
  const int h = static_cast<int>(d[1]), w = static_cast<int>(d[2]);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const auto it = std::min_element(truth_t.begin(), truth_t.end(), [&](double a, double b) {
      return std::abs(a - t[i]) < std::abs(b - t[i]);
    });
    if (it == truth_t.end() || std::abs(*it - t[i]) > 1e-4) continue;
    const size_t k = static_cast<size_t>(it - truth_t.begin());
    cv::Mat truth(h, w, CV_8UC1, const_cast<uint8_t*>(all.data() + k * static_cast<size_t>(w) * h));
    const cv::Mat ours = masks[i].empty() ? cv::Mat::zeros(h, w, CV_8UC1) : masks[i];
    if (ours.size() != truth.size()) continue;
    if (cv::countNonZero(truth) == 0 && cv::countNonZero(ours) == 0) continue;
    sum += mask_iou(ours, truth);
    ++n;
  }
  return n > 0 ? sum / n : -1.0;
}

// Hand-drawn boxes win over the automatic masks: the foreground inside each
// frame's box, or the whole box where the automatic mask found nothing there.
void confine_to_boxes(MovingRegion& region, const std::vector<ObjectBox>& boxes,
                      const std::vector<double>& t, cv::Size frame) {
  region.found_frames = 0;
  region.union_box = cv::Rect();
  for (size_t k = 0; k < t.size(); ++k) {
    const ObjectBox b = box_at(boxes, t[k]);
    const cv::Rect box =
        cv::Rect(b.x, b.y, b.width, b.height) & cv::Rect(0, 0, frame.width, frame.height);
    cv::Mat mask = cv::Mat::zeros(frame, CV_8UC1);
    if (box.area() > 0) {
      if (!region.masks[k].empty() && cv::countNonZero(region.masks[k](box)) > 0)
        region.masks[k](box).copyTo(mask(box));
      else
        mask(box).setTo(255);
    }
    region.masks[k] = mask;
    region.boxes[k] = box;
    if (box.area() > 0) {
      region.union_box = region.found_frames == 0 ? box : (region.union_box | box);
      ++region.found_frames;
    }
  }
}

// The frames a frame-rate variant's event search sees, and for each its
// index among the variant's stored frames (−1: outside the sequence window).
struct EventFrames {
  std::vector<vision::ObjectFrame> frames;
  std::vector<int> stored;
};

// A wider window [t0_s, t1_s] for a low rate's event search: decoded again,
// thinned to `fps` in step with the stored variant, whose frames lie
// `period_s` apart (so the frames they share are the same frames), and
// segmented on its own.
EventFrames wide_event_frames(io::MediaReader& reader, double t0_s, double t1_s, int fps,
                              double period_s, const std::vector<vision::ObjectFrame>& stored,
                              double t_contact_est_s, const std::vector<ObjectBox>* hand_boxes) {
  EventFrames out;
  std::vector<io::VideoFrame> frames = reader.read_video(t0_s, t1_s);
  if (frames.empty()) return out;
  std::vector<double> t;
  for (const auto& f : frames) t.push_back(f.t_s);
  // Start on the frame a whole number of periods before the first stored one.
  const double first = stored.front().t_s;
  const double start = first - std::floor((first - t.front()) / period_s + 1e-6) * period_s;
  const size_t phase = static_cast<size_t>(FrameTimeline(t).nearest_frame(start));
  std::vector<cv::Mat> bgr;
  std::vector<double> t_kept;
  for (size_t i : decimate_frames(t, fps, phase)) {
    bgr.push_back(frames[i].bgr);
    t_kept.push_back(t[i]);
  }
  const size_t key = static_cast<size_t>(FrameTimeline(t_kept).nearest_frame(t_contact_est_s));
  MovingRegion region = segment_moving_region(bgr, key);
  if (hand_boxes) confine_to_boxes(region, *hand_boxes, t_kept, bgr[0].size());
  for (size_t k = 0; k < bgr.size(); ++k) {
    vision::ObjectFrame f;
    f.bgr = bgr[k];
    f.t_s = t_kept[k];
    f.mask = region.masks[k];
    out.frames.push_back(f);
    int at = -1;
    for (size_t j = 0; j < stored.size(); ++j)
      if (std::abs(stored[j].t_s - f.t_s) < 1e-6) at = static_cast<int>(j);
    out.stored.push_back(at);
  }
  return out;
}

cv::Mat to_rgb(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace

ClipProcessor::ClipProcessor(const BuildConfig& config, const io::Manifest& manifest,
                             std::optional<io::Rig> rig, LabelOverrides labels, BoxOverrides boxes)
    : config_(config),
      manifest_(manifest),
      rig_(std::move(rig)),
      labels_(std::move(labels)),
      boxes_(std::move(boxes)) {}

ProcessedClip ClipProcessor::process(const io::ManifestEntry& entry,
                                     const std::string& split) const {
  const BuildConfig& c = config_;
  ProcessedClip out;
  ClipReport& rep = out.report;
  rep.clip_id = entry.clip_id;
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

  // Distance: the LiDAR anchor when scanned, else the manifest.
  double distance_m = 0;
  cv::Mat depth_map;
  const double full_scale = static_cast<double>(c.full_width) / width;
  const cv::Size full_size(c.full_width,
                           std::max(2, static_cast<int>(std::lround(height * full_scale / 2)) * 2));
  if (!entry.lidar.empty()) {
    if (!rig_)
      throw_input_error(
          entry.clip_id,
          "has a LiDAR scan but no --rig was given (the LiDAR-to-camera extrinsic is needed)");
    const fs::path scan_path = manifest_.resolve(entry.lidar);
    lidar::AnchorRangeOptions ao;
    ao.hint_azimuth_deg = entry.anchor_azimuth_deg;
    ao.hint_elevation_deg = entry.anchor_elevation_deg;
    if (entry.anchor_azimuth_deg && entry.anchor_elevation_deg)
      ao.selection = lidar::AnchorSelection::kHint;
    const io::PointCloud cloud = io::read_point_cloud(scan_path);
    lidar::AnchorRange ar;
    try {
      ar = lidar::estimate_anchor_range(cloud, *rig_, ao);
    } catch (const Error& e) {
      throw_input_error(scan_path.string(), e.what());
    }
    distance_m = ar.ground_range_m;
    rep.distance_source = "lidar";
    rep.anchor_range_m = ar.range_m;
    rep.anchor_spread_m = ar.spread_m;
    if (ar.ambiguous) {
      log::warn(scan_path.string(), ": ambiguous anchor: ", ar.ambiguity_reason);
      rep.reason += "ambiguous anchor (" + ar.ambiguity_reason + "); ";
    }
    if (entry.distance_m) {
      rep.manifest_distance_m = *entry.distance_m;
      const double diff = distance_m - *entry.distance_m;
      if (std::abs(diff) > c.max_distance_disagreement_m) {
        log::warn(entry.clip_id, ": LiDAR distance ", distance_m, " m differs from the manifest's ",
                  *entry.distance_m, " m by ", diff, " m");
        rep.reason += "LiDAR and manifest distances differ by " + std::to_string(diff) + " m; ";
      }
    }
    io::CameraIntrinsics small = camera;
    small.width = full_size.width;
    small.height = full_size.height;
    small.fx_px *= full_scale, small.fy_px *= full_scale;
    small.cx_px = (camera.cx_px + 0.5) * full_scale - 0.5;
    small.cy_px = (camera.cy_px + 0.5) * full_scale - 0.5;
    depth_map = lidar::project_depth_map(cloud, *rig_, small).depth_m;
  } else {
    if (!entry.distance_m)
      throw_input_error(entry.clip_id, "has neither distance_m nor a LiDAR scan");
    distance_m = *entry.distance_m;
    rep.distance_source = "manifest";
    if (entry.distance_m) rep.manifest_distance_m = *entry.distance_m;
  }
  rep.distance_m = distance_m;

  // Impacts in the audio, then one sequence per group.
  // Hand labels, when given for this clip, replace the detected onsets.
  const auto manual = labels_.find(entry.clip_id);
  std::vector<audio::ImpactOnset> onsets;
  if (manual != labels_.end()) {
    for (const CollisionLabel& l : manual->second) {
      audio::ImpactOnset o;
      o.t_onset_s = o.t_peak_s = l.t_onset_s;
      o.strength_db = 100;
      o.confidence = 1;
      onsets.push_back(o);
    }
    rep.reason += "hand-labelled onsets; ";
  } else {
    onsets = audio::detect_impact_onsets(track);
  }
  rep.onsets = static_cast<int>(onsets.size());
  if (onsets.empty()) throw_input_error(video.string(), "no impact sound found in the audio");
  const auto groups = group_onsets(onsets, c.min_window_gap_s, 3);
  const double v = sim::speed_of_sound_mps(rig_ ? rig_->temperature_c : 20.0);
  const fs::path truth_path = manifest_.path.parent_path() / "truth" / (entry.clip_id + ".json");
  std::optional<sim::ClipTruth> truth;
  if (fs::exists(truth_path)) truth = sim::read_truth(truth_path);
  if (c.oracle_video_time && !truth)
    throw_input_error(truth_path.string(),
                      "no truth file for --oracle-video-time (only simulated datasets have one)");

  vision::VideoEventOptions vo;
  vo.flow.backend = vision::parse_flow_backend(c.flow);
  vo.fine.readout_s = camera.rolling_shutter_readout_s;
  vo.fine.exposure_s = camera.exposure_s;
  vo.fine.track = vision::parse_track_source(c.event_track);
  vo.fine.fit = vision::parse_fit_model(c.event_fit);
  auto flow = vision::make_optical_flow(vo.flow);
  double iou_sum = 0;
  int iou_n = 0;

  for (size_t g = 0; g < groups.size(); ++g) {
    // The window centres on the group's loudest impact.
    const double onset = std::max_element(groups[g].begin(), groups[g].end(), [](auto& a, auto& b) {
                           return a.strength_db < b.strength_db;
                         })->t_onset_s;
    const double t_contact_est = onset - distance_m / v;
    const double t0 = t_contact_est - c.window_before_s, t1 = t_contact_est + c.window_after_s;
    std::vector<io::VideoFrame> frames = reader.read_video(t0, t1);
    if (frames.size() < 8) {
      rep.reason += "window at " + std::to_string(onset) + " s has only " +
                    std::to_string(frames.size()) + " frames; ";
      continue;
    }
    Sequence s;
    s.clip_id = entry.clip_id;
    s.window_index = static_cast<int>(g);
    s.id = groups.size() == 1 ? entry.clip_id : entry.clip_id + "_" + std::to_string(g);
    s.split = split;
    s.entry = entry;
    s.distance_m = distance_m;
    s.distance_source = rep.distance_source;
    s.anchor_range_m = rep.anchor_range_m;
    s.anchor_spread_m = rep.anchor_spread_m;
    s.device_fps = info.video->nominal_frame_rate.to_double() / info.time_mapping.video_scale;
    s.source_width = width;
    s.source_height = height;
    s.rotation_deg = info.video->rotation_deg;
    s.time_mapping = info.time_mapping.description;
    for (const auto& o : groups[g]) s.onsets_s.push_back(o.t_onset_s);
    std::vector<cv::Mat> bgr;
    for (auto& f : frames) {
      s.t_video_s.push_back(f.t_s);
      bgr.push_back(f.bgr);
    }
    const size_t key = static_cast<size_t>(FrameTimeline(s.t_video_s).nearest_frame(t_contact_est));
    MovingRegion region = segment_moving_region(bgr, key);
    if (const auto hand = boxes_.find(entry.clip_id); hand != boxes_.end()) {
      confine_to_boxes(region, hand->second, s.t_video_s, bgr[0].size());
      rep.reason += "hand-drawn boxes; ";
    }
    s.crop_box = square_crop(region.union_box, bgr[0].size(), c.crop_size);
    for (size_t k = 0; k < bgr.size(); ++k) {
      cv::Mat full, crop, mask;
      cv::resize(bgr[k], full, full_size, 0, 0, cv::INTER_AREA);
      cv::resize(bgr[k](s.crop_box), crop, {c.crop_size, c.crop_size}, 0, 0, cv::INTER_AREA);
      if (region.masks[k].empty()) {
        mask = cv::Mat::zeros(c.crop_size, c.crop_size, CV_8UC1);
      } else {
        cv::resize(region.masks[k](s.crop_box), mask, {c.crop_size, c.crop_size}, 0, 0,
                   cv::INTER_NEAREST);
        mask = mask > 0;
        mask /= 255;
      }
      s.full.push_back(full);
      s.crop.push_back(crop);
      s.crop_mask.push_back(mask);
    }
    s.collision_label = audio::collision_frame_labels(s.t_video_s, s.onsets_s);
    s.depth_map = depth_map;

    // Frame-rate variants and the collision time in each.
    for (int fps : c.fps_variants) {
      const auto idx = decimate_frames(s.t_video_s, fps);
      std::vector<int>& kept = s.fps_frames[fps];
      EventFrames ef;
      for (size_t i : idx) {
        kept.push_back(static_cast<int>(i));
        vision::ObjectFrame f;
        f.bgr = bgr[i];
        f.t_s = s.t_video_s[i];
        f.mask = region.masks[i];
        ef.frames.push_back(f);
        ef.stored.push_back(static_cast<int>(ef.stored.size()));
      }
      // Too few of the variant's frames on a side of the collision: widen
      // by its own frame period (the source's, when that is slower).
      const int n_before = static_cast<int>(
          std::count_if(ef.frames.begin(), ef.frames.end(),
                        [&](const vision::ObjectFrame& f) { return f.t_s < t_contact_est; }));
      const int n_after = static_cast<int>(ef.frames.size()) - n_before;
      if (ef.frames.size() >= 2 && std::min(n_before, n_after) < c.event_side_frames) {
        const double period =
            (ef.frames.back().t_s - ef.frames.front().t_s) / (ef.frames.size() - 1);
        const double side_s = (c.event_side_frames + 0.5) * period;
        const auto hand = boxes_.find(entry.clip_id);
        ef = wide_event_frames(reader, t_contact_est - side_s, t_contact_est + side_s, fps, period,
                               ef.frames, t_contact_est,
                               hand != boxes_.end() ? &hand->second : nullptr);
      }
      const std::vector<vision::ObjectFrame>& of = ef.frames;
      const vision::VideoEventResult r = vision::detect_video_events(of, *flow, vo);
      // The detection nearest where the sound and the distance put the
      // collision; one farther than event_max_offset_s is another motion.
      const vision::VideoEvent* best = nullptr;
      for (const auto& e : r.events)
        if (std::abs(e.t_video_s - t_contact_est) <= c.event_max_offset_s &&
            (!best ||
             std::abs(e.t_video_s - t_contact_est) < std::abs(best->t_video_s - t_contact_est)))
          best = &e;
      if (best) {
        EventRow row;
        row.clip_id = entry.clip_id;
        row.fps = fps;
        row.event = static_cast<int>(g);
        row.t_video_s = best->t_video_s;
        row.uncertainty_s = best->uncertainty_s;
        row.quality = vision::to_string(best->quality);
        row.frame_before = ef.stored[best->frame_before];
        row.frame_after = ef.stored[best->frame_after];
        row.track = vision::to_string(best->track);
        row.fit = vision::to_string(best->fit);
        row.flow_backend = best->track == vision::TrackSource::kFlow
                               ? vision::to_string(best->flow_backend)
                               : "none";
        s.events.push_back(row);
        if (!c.oracle_video_time) s.video_time_s[fps] = best->t_video_s;
      } else {
        log::debug(s.id, ": no video event at ", fps, " fps: ", r.reason);
      }
    }
    s.video_time_source = c.oracle_video_time ? "oracle" : "detected";
    if (manual != labels_.end()) {
      for (const CollisionLabel& l : manual->second)
        if (l.t_video_s && std::abs(l.t_onset_s - onset) < c.min_window_gap_s) {
          for (int fps : c.fps_variants) s.video_time_s[fps] = *l.t_video_s;
          s.video_time_source = "manual";
        }
    }
    if (c.oracle_video_time && s.video_time_source != "manual") {
      // The main object's contact nearest to the estimate from the sound.
      const sim::TruthEvent* best = nullptr;
      for (const auto& e : truth->events)
        if (e.body == 0 && (!best || std::abs(e.t_contact_s - t_contact_est) <
                                         std::abs(best->t_contact_s - t_contact_est)))
          best = &e;
      if (best)
        for (int fps : c.fps_variants) s.video_time_s[fps] = best->t_contact_s;
    }

    // Audio: the window plus the flight time of the farthest sound, so every
    // depth clip and A_impact lies inside.
    s.audio_rate_hz = track.sample_rate_hz;
    s.audio_t0_s = t0;
    s.audio = audio_slice(track, t0, (t1 - t0) + distance_m / v + c.depth_clip_s + 0.05);
    const std::vector<float> a_impact =
        audio_slice(track, onset - c.impact_lead_s, c.impact_clip_s);
    s.a_impact_t0_s = onset - c.impact_lead_s;
    s.t_collision_est_s = t_contact_est;

    // Pairs.
    std::vector<Pair> pairs;
    const uint64_t seed = mix(c.seed, hash_id(s.id));
    const int n = c.pairs_per_sequence;
    const double fps_est =
        s.t_video_s.size() > 1 ? 1.0 / FrameTimeline(s.t_video_s).median_period_s() : 240.0;
    const int label_frame = static_cast<int>(FrameTimeline(s.t_video_s).nearest_frame(onset));
    const int half_span = std::max(3, static_cast<int>(std::lround(0.05 * fps_est)));
    auto make_pair = [&](int frame, PairKind kind) {
      Pair p;
      p.kind = kind;
      p.frame = frame;
      p.rgb = to_rgb(s.crop[static_cast<size_t>(frame)]);
      p.flow = flow->compute(s.crop[static_cast<size_t>(frame)],
                             s.crop[static_cast<size_t>(std::max(frame - 1, 0))]);
      p.label = kind == PairKind::kValid ? 1 : 0;
      p.mask = kind == PairKind::kValid ? s.crop_mask[static_cast<size_t>(frame)].clone()
                                        : cv::Mat::zeros(c.crop_size, c.crop_size, CV_8UC1);
      return p;
    };
    for (int f :
         sample_pair_frames(static_cast<int>(s.crop.size()), label_frame, half_span, n, seed)) {
      Pair p = make_pair(f, PairKind::kValid);
      p.audio = a_impact;
      pairs.push_back(std::move(p));
    }
    std::vector<double> all_onsets;
    for (const auto& o : onsets) all_onsets.push_back(o.t_onset_s);
    const auto quiet =
        audio::sample_quiet_clips(track, all_onsets, n / 2, c.impact_clip_s, 0.05, seed + 1);
    const auto other_frames = sample_pair_frames(static_cast<int>(s.crop.size()), label_frame,
                                                 static_cast<int>(s.crop.size()), n, seed + 2);
    for (size_t i = 0; i < quiet.size(); ++i) {
      Pair p = make_pair(other_frames[i], PairKind::kQuietAudio);
      p.audio = audio_slice(track, quiet[i], c.impact_clip_s);
      pairs.push_back(std::move(p));
    }
    for (size_t i = quiet.size(); i < static_cast<size_t>(n); ++i)
      pairs.push_back(make_pair(other_frames[i], PairKind::kOtherImpact));

    if (truth && !truth->mask_file.empty()) {
      const fs::path mask_file = truth_path.parent_path() / truth->mask_file;
      if (fs::exists(mask_file)) {
        s.mask_iou = truth_mask_iou(mask_file, s.t_video_s, region.masks);
        if (s.mask_iou >= 0) iou_sum += s.mask_iou, ++iou_n;
      }
    }
    rep.windows += (rep.windows.empty() ? "" : ";") + std::to_string(t0) + "-" + std::to_string(t1);
    out.sequences.push_back(std::move(s));
    out.pairs.push_back(std::move(pairs));
    out.a_impact.push_back(a_impact);
  }
  rep.sequences = static_cast<int>(out.sequences.size());
  rep.mask_iou = iou_n > 0 ? iou_sum / iou_n : -1;
  if (out.sequences.empty())
    throw_input_error(video.string(), "no usable collision window (" + rep.reason + ")");
  return out;
}

}  // namespace fbd::dataset
