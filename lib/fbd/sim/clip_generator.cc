#include "fbd/sim/clip_generator.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "fbd/core/error.h"
#include "fbd/core/time_base.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/lvx.h"
#include "fbd/io/media_writer.h"
#include "fbd/io/truth.h"
#include "fbd/sim/ambient_noise.h"
#include "fbd/sim/camera_model.h"
#include "fbd/sim/impact_sound.h"
#include "fbd/sim/livox_scan.h"
#include "fbd/sim/propagation.h"
#include "fbd/sim/renderer.h"
#include "fbd/sim/rng.h"
#include "fbd/sim/scene.h"
#include "fbd/sim/scene_scan.h"

namespace fbd::sim {
namespace fs = std::filesystem;

ClipPaths clip_paths(const SimulationConfig& c, const std::string& id) {
  ClipPaths p;
  p.video = fs::path("clips") / (id + "." + c.container);
  if (c.lidar) p.lidar = fs::path("lidar") / (id + ".lvx");
  if (c.lidar && c.pcd) p.pcd = fs::path("lidar") / (id + ".pcd");
  p.truth = fs::path("truth") / (id + ".json");
  if (c.masks) p.mask = fs::path("truth") / (id + "_mask.h5");
  return p;
}

ClipGenerator::ClipGenerator(const SimulationConfig& config,
                             std::shared_ptr<const SampleLibrary> samples)
    : config_(config), samples_(std::move(samples)) {}

namespace {

double norm3(const Eigen::Vector3d& v) {
  return v.norm();
}

bool audible(const Contact& c) {
  return c.impact_speed_mps >= 0.15;
}

// The dry sound of one contact of a body.
SourceSignal contact_sound(const ObjectSpec& body, MotionKind motion, const Contact& contact,
                           bool indoor, const SampleLibrary* samples, Rng& rng,
                           std::string* label) {
  if (motion == MotionKind::kWalking) {
    FootstepParams f;
    f.surface = indoor ? StrikeSurface::kWood : StrikeSurface::kConcrete;
    f.heel_speed_mps = std::max(0.1, contact.impact_speed_mps);
    *label = "footstep";
    return synthesize_footstep(f, rng);
  }
  if (motion == MotionKind::kHammer) {
    HammerStrikeParams h;
    h.surface = indoor ? StrikeSurface::kWood : StrikeSurface::kConcrete;
    h.speed_mps = std::max(0.5, contact.impact_speed_mps);
    *label = "hammer";
    return synthesize_hammer_strike(h, rng);
  }
  if (samples) {
    const RecordedImpact& r = samples->pick(rng);
    SourceSignal s = r.signal;
    // Recorded hits are peak-normalised; scale like a synthesized impact of this speed.
    const float gain =
        static_cast<float>(0.3 * std::clamp(contact.impact_speed_mps / 3.0, 0.1, 2.0));
    for (float& x : s.samples) x *= gain;
    *label = "sample:" + r.path.filename().string();
    return s;
  }
  ImpactParams p;
  p.material = body.material;
  p.size_m = body.size_m.maxCoeff();
  p.mass_kg = body.mass_kg;
  p.speed_mps = std::max(0.05, contact.impact_speed_mps);
  *label = "synth:" + to_string(body.material);
  return synthesize_impact(p, rng);
}

Eigen::Vector3d camera_to_livox(const Eigen::Vector3d& p) {
  return {p.z(), -p.x(), -p.y()};
}

}  // namespace

io::ManifestEntry ClipGenerator::generate(const ClipPlan& plan) const {
  const SimulationConfig& c = config_;
  const ClipPaths paths = clip_paths(c, plan.clip_id);
  const Trajectory traj = build_trajectory(plan, c.seed);
  if (traj.contacts().empty()) throw_internal_error(plan.clip_id, "the motion has no contact");
  const bool indoor = is_indoor(plan.environment);

  CameraOptions cam_opts;
  cam_opts.width_px = c.width;
  cam_opts.height_px = c.height;
  cam_opts.hfov_deg = c.hfov_deg;
  cam_opts.zoom = plan.zoom;
  cam_opts.pitch_deg = plan.pitch_deg;
  cam_opts.readout_s = plan.readout_s;
  const CameraModel camera(cam_opts);

  // World points are in the level frame of trajectory.h; the camera is pitched.
  const Contact& first = *std::find_if(traj.contacts().begin(), traj.contacts().end(),
                                       [](const Contact& k) { return k.body == 0; });
  const double distance_m = norm3(first.position_m);

  Rng scene_rng = make_rng(c.seed, plan.index, RngStream::kScene);
  SceneParams scene_params = random_scene_params(plan.environment, first.position_m.z(),
                                                 plan.ground_y_m, scene_rng, plan.distractors);
  if (plan.clutter)
    add_clutter(&scene_params, first.position_m.z(), 0.5 * c.width / camera.focal_px(),
                plan.clutter_seed);
  const Scene scene(scene_params, camera);
  RenderConfig rc;
  rc.motion_blur = c.motion_blur;
  rc.exposure_s = plan.exposure_s;
  rc.rolling_shutter = plan.readout_s > 0;
  rc.sensor_noise = c.sensor_noise;
  rc.distractors = c.distractors;
  rc.shake_px = plan.shake_px;
  rc.shake_seed = plan.shake_seed;
  VideoRenderer renderer(scene, camera, traj, rc, make_rng(c.seed, plan.index, RngStream::kRender));

  // ---- Audio track ----
  PropagationConfig prop;
  prop.temperature_c = plan.temperature_c;
  prop.relative_humidity_pct = c.humidity_pct;
  prop.reverb = c.reverb && indoor;
  prop.rt60_s = plan.environment == Environment::kBasketballCourt ? 1.5 : 0.5;
  prop.ground_reflection = c.ground_reflection;
  prop.air_absorption = c.air_absorption;
  prop.mic_height_m = plan.ground_y_m;
  const size_t n_samples = static_cast<size_t>(std::ceil(plan.duration_s * kSoundSampleRateHz));
  std::vector<float> mic(n_samples, 0.0f);
  Rng sound_rng = make_rng(c.seed, plan.index, RngStream::kSound);
  Rng prop_rng = make_rng(c.seed, plan.index, RngStream::kPropagation);

  io::ClipTruth truth;
  truth.speed_of_sound_mps = speed_of_sound_mps(plan.temperature_c);
  const SampleLibrary* samples = plan.recorded_sample ? samples_.get() : nullptr;
  double first_arrival_s = -1;
  const MotionKind main_motion = plan.bodies[0].motion;
  // Walking has two shoes, a hammer one head; both sound as the human motion.
  const int human_bodies = main_motion == MotionKind::kWalking  ? 2
                           : main_motion == MotionKind::kHammer ? 1
                                                                : 0;
  for (const Contact& k : traj.contacts()) {
    if (k.t_s >= plan.duration_s) continue;
    io::TruthEvent ev;
    ev.body = k.body;
    ev.kind = to_string(k.kind);
    ev.t_contact_s = k.t_s;
    ev.distance_m = norm3(k.position_m);
    ev.impact_speed_mps = k.impact_speed_mps;
    ev.position_m = {k.position_m.x(), k.position_m.y(), k.position_m.z()};
    ev.t_audio_arrival_s = k.t_s + ev.distance_m / truth.speed_of_sound_mps + plan.av_offset_s;
    ev.audible = audible(k) && ev.t_audio_arrival_s < plan.duration_s;
    if (ev.audible) {
      const SourceSignal src = contact_sound(
          traj.body(k.body), k.body < human_bodies ? main_motion : MotionKind::kFreeFall, k, indoor,
          k.body == 0 && human_bodies == 0 ? samples : nullptr, sound_rng, &ev.sound);
      const SourceArrival a =
          add_source(mic, src, k.t_s + plan.av_offset_s, ev.distance_m, prop, prop_rng);
      ev.t_audio_arrival_s = a.direct_arrival_s;
      if (first_arrival_s < 0) first_arrival_s = a.direct_arrival_s;
    }
    truth.events.push_back(ev);
  }
  if (first_arrival_s < 0) throw_internal_error(plan.clip_id, "no audible contact inside the clip");

  if (plan.distractor_sound) {
    // An off-screen footstep or impact somewhere else, at its own distance.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    io::DistractorSound d;
    const bool step = u(sound_rng) < 0.5;
    d.kind = step ? "footstep" : "impact";
    d.distance_m = c.distance_min_m + u(sound_rng) * (c.distance_max_m - c.distance_min_m);
    const double t_emit = u(sound_rng) * plan.duration_s * 0.8;
    SourceSignal src;
    if (step) {
      FootstepParams f;
      src = synthesize_footstep(f, sound_rng);
    } else {
      ImpactParams p;
      p.material = kAllMaterials[static_cast<size_t>(u(sound_rng) * 5.999)];
      src = synthesize_impact(p, sound_rng);
    }
    d.t_audio_arrival_s =
        add_source(mic, src, t_emit, d.distance_m, prop, prop_rng).direct_arrival_s;
    truth.distractor_sounds.push_back(d);
  }

  // Background noise against the first impact's loudness.
  {
    Rng noise_rng = make_rng(c.seed, plan.index, RngStream::kNoise);
    const size_t begin = static_cast<size_t>(std::max(0.0, first_arrival_s) * kSoundSampleRateHz);
    const size_t end = std::min(mic.size(), begin + static_cast<size_t>(0.05 * kSoundSampleRateHz));
    double snr = plan.snr_db;
    for (const std::string& type : plan.noise_types) {
      add_noise_at_snr(mic, parse_noise_type(type), snr, noise_rng, {}, begin, end);
      snr += 6.0;  // secondary noise types sit below the main one
    }
    // Phone gain: the loudest moment near full scale, occasionally clipping.
    float peak = 0;
    for (float x : mic) peak = std::max(peak, std::abs(x));
    std::uniform_real_distribution<double> target(0.3, 1.2);
    if (peak > 0) {
      const float gain = static_cast<float>(std::min(2000.0, target(noise_rng) / peak));
      for (float& x : mic) x *= gain;
    }
    finish_microphone(mic, prop);
  }

  // ---- Video + audio file ----
  const fs::path root = c.out;
  io::MediaWriterConfig wc;
  wc.width = c.width;
  wc.height = c.height;
  wc.frame_rate = Rational{static_cast<int64_t>(std::llround(plan.fps * 1000)), 1000}.reduced();
  wc.crf = c.crf;
  wc.bitrate_bps = static_cast<int64_t>(c.video_bitrate_mbps * 1e6);
  wc.preset = c.preset;
  wc.audio_codec = io::parse_audio_codec(c.audio_codec);
  wc.encoder_threads = 1;  // clips run in parallel already
  wc.metadata["comment"] = "fbd-simulate " + plan.clip_id;
  const int64_t n_frames = static_cast<int64_t>(std::floor(plan.duration_s * plan.fps));
  io::H5Store* mask_store = nullptr;
  std::unique_ptr<io::H5Store> masks;
  if (c.masks) {
    masks = std::make_unique<io::H5Store>(io::H5Store::create(root / paths.mask));
    mask_store = masks.get();
  }
  {
    io::MediaWriter writer(root / paths.video, wc);
    RenderedFrame frame;
    size_t written = 0;
    std::vector<uint8_t> mask_batch;
    std::vector<double> mask_times;
    for (int64_t k = 0; k < n_frames; ++k) {
      const double t = frame_time_s(k, wc.frame_rate);
      renderer.render_into(t, &frame);
      writer.write_frame(frame.bgr, t);
      const size_t until =
          std::min(mic.size(), static_cast<size_t>(sample_index(frame_time_s(k + 1, wc.frame_rate),
                                                                kSoundSampleRateHz)));
      if (until > written) writer.write_audio(mic.data() + written, until - written);
      written = std::max(written, until);
      io::TruthFrame tf;
      tf.t_s = t;
      tf.visible = frame.target_visible && frame.bbox.area() > 0;
      if (tf.visible) tf.bbox = {frame.bbox.x, frame.bbox.y, frame.bbox.width, frame.bbox.height};
      truth.frames.push_back(tf);
      if (mask_store) {
        const size_t px = static_cast<size_t>(c.width) * c.height;
        const cv::Mat labels = frame.mask.isContinuous() ? frame.mask : frame.mask.clone();
        mask_batch.insert(mask_batch.end(), labels.data, labels.data + px);
        mask_times.push_back(t);
        if (mask_times.size() == 64 || k + 1 == n_frames) {
          mask_store->append("/mask", mask_batch,
                             {static_cast<uint64_t>(mask_times.size()),
                              static_cast<uint64_t>(c.height), static_cast<uint64_t>(c.width)});
          mask_store->append("/t_s", mask_times, {static_cast<uint64_t>(mask_times.size())});
          mask_batch.clear();
          mask_times.clear();
        }
      }
    }
    if (written < mic.size()) writer.write_audio(mic.data() + written, mic.size() - written);
    writer.finish();
  }
  if (mask_store) {
    mask_store->set_attr("/", "clip_id", plan.clip_id);
    mask_store->set_attr("/mask", "meaning",
                         std::string("body index + 1 where a sound-making body is, 0 elsewhere"));
    mask_store->commit();
  }

  // ---- LiDAR anchor scan ----
  std::optional<SensorDirection> anchor_hint;
  if (c.lidar) {
    Rng lidar_rng = make_rng(c.seed, plan.index, RngStream::kLidar);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ScanScene scan = scan_scene_of(scene_params, camera);
    ScanAnchor anchor;
    anchor.shape = u(lidar_rng) < 0.5 ? AnchorShape::kBox : AnchorShape::kCone;
    const double edge = 0.3 + 0.2 * u(lidar_rng);
    anchor.size_m = {edge, edge, anchor.shape == AnchorShape::kCone ? edge * 1.5 : edge};
    const double height_above_floor = 0.6 + 0.5 * u(lidar_rng);
    const Eigen::Vector3d centre_world(first.position_m.x(), plan.ground_y_m - height_above_floor,
                                       first.position_m.z());
    const Eigen::Vector3d centre = camera_to_livox(centre_world);
    anchor.center_m = {centre.x(), centre.y(), centre.z()};
    anchor.yaw_deg = 90.0 * u(lidar_rng);
    scan.anchor = anchor;
    // The LiDAR is fixed to the phone, as on a real rig: it shares the camera's
    // pitch, and its offset is in camera axes, so rig.toml's one lidar→camera
    // transform holds for every clip whatever its aim.
    LidarPose pose;
    const Eigen::Vector3d off(c.lidar_offset_m[0], c.lidar_offset_m[1], c.lidar_offset_m[2]);
    const Eigen::Vector3d off_l = camera_to_livox(camera.camera_to_world(off));
    pose.position_m = {off_l.x(), off_l.y(), off_l.z()};
    pose.pitch_deg = plan.pitch_deg;  // Livox pitch turns x (forward) toward −z (down)
    LivoxScanOptions so;
    so.duration_s = c.lidar_duration_s;
    so.range_noise_m = c.lidar_range_noise_m;
    const LivoxScan result = simulate_livox_scan(scan, pose, so, lidar_rng);
    io::write_lvx(root / paths.lidar, mid70_device_info(), result.frames);
    if (c.pcd) {
      io::LidarRecording rec;
      rec.frames = result.frames;
      io::write_point_cloud_pcd(root / paths.pcd, io::merge_frames(rec));
    }
    // The trees and the clutter of the scan can lie nearer the optical axis
    // than the anchor: the operator marks it in the scan's viewer.
    anchor_hint = sensor_direction(pose, anchor.center_m);
    const Eigen::Vector3d centre_camera = camera.world_to_camera(centre_world);
    truth.anchor_center_m = {centre_camera.x(), centre_camera.y(), centre_camera.z()};
    truth.anchor_range_m = centre_world.norm();
  }

  // ---- Manifest row and truth (last: marks the clip complete) ----
  io::ManifestEntry e;
  e.clip_id = plan.clip_id;
  e.video = paths.video;
  e.lidar = paths.lidar;
  e.distance_m = distance_m;
  e.object = object_label(plan);
  e.material = material_label(plan);
  e.motion = motion_label(plan);
  e.environment = to_string(plan.environment);
  if (anchor_hint) {
    // To a tenth of a degree, as read off a viewer.
    e.anchor_azimuth_deg = std::round(anchor_hint->azimuth_deg * 10) / 10;
    e.anchor_elevation_deg = std::round(anchor_hint->elevation_deg * 10) / 10;
  }
  truth.entry = e;
  truth.fps = plan.fps;
  truth.width = c.width;
  truth.height = c.height;
  truth.zoom = plan.zoom;
  truth.pitch_deg = plan.pitch_deg;
  truth.readout_s = rc.rolling_shutter ? cam_opts.readout_s : 0.0;
  truth.exposure_s = rc.exposure_s;
  truth.shake_px = plan.shake_px;
  truth.clutter = plan.clutter;
  truth.temperature_c = plan.temperature_c;
  truth.av_offset_s = plan.av_offset_s;
  truth.snr_db = plan.snr_db;
  truth.distance_m = distance_m;
  truth.mask_file = c.masks ? paths.mask.filename().string() : "";
  io::write_truth(root / paths.truth, truth);
  return e;
}

}  // namespace fbd::sim
