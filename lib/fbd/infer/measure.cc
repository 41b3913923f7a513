#include "fbd/infer/measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fbd/clip/impacts.h"
#include "fbd/core/acoustics.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/stopwatch.h"
#include "fbd/core/strprintf.h"
#include "fbd/infer/flash_measure.h"
#include "fbd/infer/model_folder.h"
#include "fbd/infer/monocular_depth.h"
#include "fbd/infer/pipeline.h"
#include "fbd/io/csv.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"

namespace fbd::infer {
namespace fs = std::filesystem;
namespace {

struct Window {
  double t0_s = -1e300, t1_s = 1e300;
};

Window parse_window(const std::string& text) {
  Window w;
  if (text.empty()) return w;
  const size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    size_t used = 0;
    w.t0_s = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("start");
    const std::string end = text.substr(colon + 1);
    w.t1_s = std::stod(end, &used);
    if (used != end.size()) throw std::invalid_argument("end");
  } catch (const std::exception&) {
    throw_input_error("--window", "'" + text + "' is not START:END in seconds");
  }
  if (!(w.t1_s > w.t0_s)) throw_input_error("--window", "'" + text + "' ends before it starts");
  return w;
}

// A window that misses the clip, or a rate above the one it was captured
// at, would give "no impact" or rows labelled with a rate nobody timed:
// both are refused once the clip's header is read, before its audio is.
void check_against_clip(const MeasureConfig& config, const Window& w, const io::MediaInfo& info,
                        const std::string& clip) {
  // File and real time differ for slow motion: the window must miss both.
  double t0_s = 0, t1_s = info.duration_s;
  for (const auto& [start, duration] :
       {std::pair{info.video->start_time_s, info.video->duration_s},
        info.audio ? std::pair{info.audio->start_time_s, info.audio->duration_s}
                   : std::pair{0.0, 0.0}}) {
    t0_s = std::min(t0_s, start);
    t1_s = std::max(t1_s, start + duration);
  }
  char span[96];
  std::snprintf(span, sizeof span, "%.3f to %.3f s", t0_s, t1_s);
  if (!config.window.empty() && t1_s > t0_s && (w.t1_s <= t0_s || w.t0_s >= t1_s))
    throw_input_error(clip, "--window " + config.window + " lies outside the clip (" + span + ")");
  const double file_fps = info.video->nominal_frame_rate.to_double();
  const double scale = info.time_mapping.video_scale > 0 ? info.time_mapping.video_scale : 1.0;
  const double capture_fps =
      info.time_mapping.capture_fps > 0 ? info.time_mapping.capture_fps : file_fps / scale;
  if (!(capture_fps > 0)) return;  // unknown: every rate is tried
  for (int fps : config.fps)
    if (fps > capture_fps * 1.01)
      throw_input_error(clip, "--fps " + std::to_string(fps) + ": the clip was captured at " +
                                  strprintf("%.4g", capture_fps) + " fps; it has no faster rate");
}

// Flash events: each flash seen with the bang heard seconds later
// (flash_measure.h), as physics rows of `m`.
void add_flash_events(Measurement& m, const MeasureConfig& config, const Window& window,
                      io::MediaReader& reader, const io::AudioTrack& track) {
  FlashMeasureOptions o;
  o.min_distance_m = config.flash_min_distance_m;
  o.max_distance_m = config.flash_max_distance_m;
  o.speed_of_sound_mps = m.speed_of_sound_mps;
  o.av_offset_s = m.av_offset_s;
  o.av_offset_spread_s = m.av_offset_spread_s;
  o.t0_s = window.t0_s;
  o.t1_s = window.t1_s;
  const FlashMeasurement f = measure_flashes(reader, track, o);
  const io::MediaInfo& info = reader.info();
  const int fps = static_cast<int>(std::lround(info.video->nominal_frame_rate.to_double()));
  m.flashes = static_cast<int>(f.pairs.size());
  if (f.pairs.empty()) m.notes.push_back("no flash event: " + f.reason);
  for (const FlashPair& p : f.pairs) {
    MeasuredEvent ev;
    ev.event = "flash";
    ev.index = p.index;
    ev.fps = fps;
    ev.method = "physics";
    ev.t_video_s = p.flash.t_flash_s;
    if (p.bang) ev.t_audio_s = p.bang->t_bang_s;
    ev.depth_m = p.depth_m;
    ev.uncertainty_m = p.uncertainty_m;
    ev.box[0] = p.flash.box.x, ev.box[1] = p.flash.box.y, ev.box[2] = p.flash.box.width;
    ev.box[3] = p.flash.box.height;
    ev.quality = p.quality;
    ev.reason = p.reason;
    if (ev.depth_m)
      m.events.push_back(ev);
    else
      m.notes.push_back("flash " + std::to_string(ev.index) + " at " +
                        std::to_string(p.flash.t_flash_s) + " s: no depth (" + ev.reason + ")");
  }
}

// One contact makes one sound. Windows of impacts close in time can time the
// same contact; sounds from one place arrive in the order of their contacts,
// so the earliest sound keeps it and a later one is dropped with a note.
void keep_one_sound_per_contact(Measurement& m) {
  std::vector<MeasuredEvent> kept;
  for (const MeasuredEvent& e : m.events) {
    const double half_frame_s = 0.5 / std::max(e.fps, 1);
    const auto same = std::find_if(kept.begin(), kept.end(), [&](const MeasuredEvent& k) {
      return k.event == e.event && k.method == e.method && k.fps == e.fps && k.t_video_s &&
             e.t_video_s && std::abs(*k.t_video_s - *e.t_video_s) < half_frame_s;
    });
    if (same == kept.end()) {
      kept.push_back(e);
      continue;
    }
    char t[32];
    std::snprintf(t, sizeof t, "%.4f", *e.t_video_s);
    m.notes.push_back("impact " + std::to_string(e.index) + " at " + std::to_string(e.fps) +
                      " fps, " + e.method + ": no depth (its contact at " + t + " s is impact " +
                      std::to_string(same->index) + "'s, an earlier sound)");
  }
  m.events = std::move(kept);
}

}  // namespace

Measurement measure(const MeasureConfig& config, bool temperature_given) {
  if (config.clip.empty()) throw_input_error("clip", "give the recording to measure");
  if (fs::is_directory(config.clip))
    throw_input_error(config.clip.string(), "is a folder, not a recording");
  if (config.method != "auto" && config.method != "physics" && config.method != "learned")
    throw_input_error("--method", "'" + config.method + "' is not auto, physics or learned");
  if (config.event != "auto" && config.event != "impact" && config.event != "flash")
    throw_input_error("--event", "'" + config.event + "' is not auto, impact or flash");
  if (config.event == "flash" && config.method == "learned")
    throw_input_error("--event", "flash events have no learned method: use --method physics");
  const bool impacts = config.event != "flash";
  const bool learned = impacts && (config.method == "learned" ||
                                   (config.method == "auto" && !config.models.empty()));
  const bool physics = impacts && config.method != "learned";
  if (learned && config.models.empty())
    throw_input_error("--method", "learned needs --models (a folder of fbd-train runs)");
  if (!(config.max_distance_m > 0)) throw_input_error("--max-distance-m", "must be positive");
  if (!(config.window_margin_s > 0)) throw_input_error("--window-margin-s", "must be positive");
  if (!(config.impact_gap_s >= 0)) throw_input_error("--impact-gap-s", "must not be negative");
  if (config.max_impacts < 1) throw_input_error("--max-impacts", "must be at least 1");
  // As fbd-train checks the temperature and fbd-eval the threshold: 500 °C
  // would give a speed of sound and a threshold of 2 no pair, without a word.
  if (!(config.temperature_c > -60 && config.temperature_c < 60))
    throw_input_error("--temperature-c", "must be an air temperature in (-60, 60) °C");
  if (!(config.pair_threshold > 0 && config.pair_threshold < 1))
    throw_input_error("--pair-threshold", "must lie in (0, 1)");
  for (int fps : config.fps)
    if (fps <= 0) throw_input_error("--fps", "rates must be positive, got " + std::to_string(fps));
  const Window window = parse_window(config.window);

  Measurement m;
  m.clip = config.clip.string();
  std::optional<io::Rig> rig;
  if (!config.rig.empty()) rig = io::read_rig(config.rig);
  m.temperature_c = temperature_given ? config.temperature_c : rig ? rig->temperature_c : 20.0;
  m.temperature_source = temperature_given ? "--temperature-c" : rig ? "rig" : "default";
  m.speed_of_sound_mps = speed_of_sound_mps(m.temperature_c);
  if (rig && rig->has_av_offset) {
    m.av_offset_s = rig->av_offset_s;
    m.av_offset_spread_s = rig->av_offset_spread_s;
    m.offset_source = "rig";
  } else {
    m.offset_source = "none (assumed 0)";
    m.notes.push_back("no audio-video offset (av_offset_s) in a rig: assumed 0");
  }

  // Models first, so a bad folder is refused before the clip is decoded.
  std::shared_ptr<const CorrespondenceNet> net;
  std::shared_ptr<const DepthEstimator> depth;
  if (learned) {
    const ModelSet models = find_models(config.models);
    if (models.mavnet.empty() || !models.depth.count("direct"))
      throw_input_error(config.models.string(),
                        "needs a MAVNet run and a depth run (direct) for the learned method");
    net = std::make_shared<CorrespondenceNet>(models.mavnet);
    depth = std::make_shared<DepthEstimator>(models.depth.at("direct"));
  }
  std::unique_ptr<MonocularDepth> scene_net;
  SceneDepthOptions scene_options;
  if (!config.scene_depth.empty()) {
    if (config.scene_anchor != "physics" && config.scene_anchor != "learned")
      throw_input_error("--scene-anchor",
                        "'" + config.scene_anchor + "' is not physics or learned");
    if ((config.scene_anchor == "physics" && !physics) ||
        (config.scene_anchor == "learned" && !learned))
      throw_input_error("--scene-anchor", "the " + config.scene_anchor +
                                              " method does not run here, so it cannot anchor "
                                              "the scene's map");
    check_depth_map_path(config.scene_depth);
    scene_options.region = vision::parse_anchor_region(config.scene_region);
    if (config.scene_frame_width < 0)
      throw_input_error("--scene-frame-width", "must not be negative");
    fs::path model = config.scene_model;
    if (model.empty() && !config.models.empty()) model = find_models(config.models).monodepth;
    if (model.empty())
      throw_input_error("--scene-depth",
                        "needs a monocular network: --scene-model, or --models "
                        "with a monodepth run (fbd-train monodepth)");
    scene_net = load_monocular_model(
        model, config.scene_output,
        {config.scene_input_width, config.scene_input_height, config.scene_multiple_of,
         config.scene_mean, config.scene_std, "--scene-mean"});
    scene_options.frame_width_px =
        config.scene_frame_width > 0 ? config.scene_frame_width : scene_net->frame_width_px();
    m.scene_model = model.string();
    m.scene_file = config.scene_depth.string();
  }

  auto t = Clock::now();
  io::MediaReader reader(config.clip);
  const io::MediaInfo& info = reader.info();
  if (!info.video) throw_input_error(m.clip, "has no video stream (the collision must be seen)");
  if (!reader.has_audio())
    throw_input_error(m.clip, "has no audio stream (the collision must be heard)");
  check_against_clip(config, window, info, m.clip);
  const int rate_hz = depth ? depth->audio_rate_hz() : 48000;
  const io::AudioTrack track = reader.read_audio(rate_hz);
  if (track.samples.empty()) throw_input_error(m.clip, "has an empty audio stream");
  const double audio_s = seconds_since(t);

  io::CameraIntrinsics camera =
      io::default_intrinsics(info.video->width, info.video->height, rig ? rig->hfov_deg : 67.0);
  if (rig && !rig->cameras.empty()) {
    try {
      camera = rig->camera_for(config.clip.stem().string());
    } catch (const Error&) {
      m.notes.push_back("the rig describes no camera for this clip: its readout is taken as 0");
    }
  }

  PipelineOptions po;
  po.chain.max_distance_m = config.max_distance_m;
  po.chain.window_before_s = po.chain.window_after_s = config.window_margin_s;
  po.chain.impacts.group_gap_s = config.impact_gap_s;
  po.chain.impacts.max_groups = config.max_impacts;
  po.chain.impacts.keep_within_db = config.impact_within_db;
  po.chain.speed_of_sound_mps = m.speed_of_sound_mps;
  po.chain.fps = config.fps;
  po.chain.timing.events.fine.readout_s = camera.rolling_shutter_readout_s;
  po.chain.timing.events.fine.exposure_s = camera.exposure_s;
  po.av_offset_s = m.av_offset_s;
  po.mavnet.pair_threshold = config.pair_threshold;
  if (impacts && !config.window.empty()) {
    std::vector<audio::ImpactOnset> kept;
    for (const auto& o : clip::find_impacts(track, po.chain.impacts).onsets)
      if (o.t_onset_s >= window.t0_s && o.t_onset_s <= window.t1_s) kept.push_back(o);
    po.chain.given_onsets = kept;
  }

  StageSeconds stages;
  double stages_scene_s = 0;
  auto add_events = [&](const RecordingEstimate& est, const std::string& method) {
    stages += est.seconds;
    m.impacts = std::max(m.impacts, est.groups);
    for (const std::string& w : est.warnings) m.notes.push_back(method + ": " + w);
    for (const EventEstimate& e : est.events) {
      if (!e.has_mask) continue;
      EventTrace trace{e.group, method, e.trace, {}};
      for (const RateEstimate& r : e.rates)
        if (r.split) trace.contacts.push_back(*r.split);
      m.traces.push_back(std::move(trace));
    }
    for (const EventEstimate& e : est.events)
      for (const RateEstimate& r : e.rates) {
        MeasuredEvent ev;
        ev.index = e.group;
        ev.fps = r.fps;
        ev.method = method;
        ev.t_video_s = r.t_video_s;
        ev.quality = r.quality;
        if (method == "physics") ev.t_audio_s = e.arrival.t_arrival_s;
        ev.audio_in_one_band = e.onset_band_high_hz > 0;
        if (!e.box.empty()) {
          ev.box[0] = e.box.x, ev.box[1] = e.box.y, ev.box[2] = e.box.width;
          ev.box[3] = e.box.height;
        }
        if (!e.has_mask) {
          ev.reason = e.mask_reason.empty() ? "no object mask" : e.mask_reason;
        } else if (!r.t_video_s) {
          ev.reason = r.reason;
        } else if (method == "physics") {
          ev.depth_m = r.depth_physics_m;
          ev.uncertainty_m =
              m.speed_of_sound_mps * std::sqrt(r.uncertainty_s * r.uncertainty_s +
                                               e.arrival.uncertainty_s * e.arrival.uncertainty_s +
                                               m.av_offset_spread_s * m.av_offset_spread_s);
        } else {
          const auto d = r.learned_depth_m.find("direct");
          if (d != r.learned_depth_m.end()) ev.depth_m = d->second;
          ev.uncertainty_m = m.speed_of_sound_mps * r.uncertainty_s;
        }
        if (ev.depth_m)
          m.events.push_back(ev);
        else
          m.notes.push_back("impact " + std::to_string(ev.index) + " at " + std::to_string(ev.fps) +
                            " fps, " + method + ": no depth (" + ev.reason + ")");
      }
  };
  auto segmentations = std::make_shared<SegmentationCache>(po.mavnet.proposal);
  if (learned) {
    po.masks = MaskMethod::kMavnet;
    add_events(Pipeline(po, net, {depth}).run(reader, track, segmentations), "learned");
  }
  if (physics) {
    po.masks = MaskMethod::kAutomatic;
    add_events(Pipeline(po, nullptr, {}).run(reader, track, segmentations), "physics");
  }
  std::stable_sort(m.events.begin(), m.events.end(),
                   [](const MeasuredEvent& a, const MeasuredEvent& b) {
                     return a.index != b.index ? a.index < b.index : a.fps > b.fps;
                   });
  keep_one_sound_per_contact(m);
  if (scene_net) {
    // Each impact once, at its highest rate (events are sorted so).
    std::vector<SceneImpact> anchors;
    for (const MeasuredEvent& e : m.events)
      if (e.method == config.scene_anchor && e.depth_m && e.t_video_s && e.box[2] > 0 &&
          (anchors.empty() || anchors.back().index != e.index))
        anchors.push_back(
            {e.index, *e.t_video_s, cv::Rect(e.box[0], e.box[1], e.box[2], e.box[3]), *e.depth_m});
    t = Clock::now();
    m.scene = anchor_scene_depth(*scene_net, reader, camera, anchors, scene_options);
    stages_scene_s = seconds_since(t);
    if (!m.scene->ok()) m.notes.push_back("scene depth: " + m.scene->reason);
  }
  m.stage_seconds = {{"open and audio", audio_s},       {"impacts", stages.impacts},
                     {"decode", stages.decode},         {"masks", stages.masks},
                     {"contact timing", stages.timing}, {"depth regressor", stages.depth},
                     {"scene depth", stages_scene_s}};
  if (impacts && m.impacts == 0)
    m.notes.push_back(config.window.empty()
                          ? "no impact sound found in the audio"
                          : "no impact sound found in the window " + config.window);
  if (config.event == "flash" || (config.event == "auto" && m.events.empty())) {
    if (config.event == "auto")
      m.notes.push_back("event auto: no impact gave a depth, so flash events were searched");
    add_flash_events(m, config, window, reader, track);
  } else if (config.event == "auto") {
    m.notes.push_back("event auto: impacts gave depths, so flash events were not searched");
  }
  return m;
}

void write_measurement_json(const fs::path& path, const Measurement& m) {
  nlohmann::json events = nlohmann::json::array();
  for (const MeasuredEvent& e : m.events) {
    nlohmann::json j{{"event", e.event},
                     {"index", e.index},
                     {"fps", e.fps},
                     {"method", e.method},
                     {"quality", e.quality},
                     {"box", {e.box[0], e.box[1], e.box[2], e.box[3]}},
                     {"uncertainty_m", e.uncertainty_m}};
    j["t_video_s"] = e.t_video_s ? nlohmann::json(*e.t_video_s) : nlohmann::json();
    j["t_audio_s"] = e.t_audio_s ? nlohmann::json(*e.t_audio_s) : nlohmann::json();
    j["depth_m"] = e.depth_m ? nlohmann::json(*e.depth_m) : nlohmann::json();
    if (!e.reason.empty()) j["reason"] = e.reason;
    events.push_back(j);
  }
  nlohmann::json root{{"clip", m.clip},
                      {"temperature_c", m.temperature_c},
                      {"temperature_source", m.temperature_source},
                      {"speed_of_sound_mps", m.speed_of_sound_mps},
                      {"av_offset_s", m.av_offset_s},
                      {"av_offset_spread_s", m.av_offset_spread_s},
                      {"offset_source", m.offset_source},
                      {"impacts", m.impacts},
                      {"flashes", m.flashes},
                      {"events", events}};
  if (m.scene) {
    const SceneDepth& s = *m.scene;
    nlohmann::json j{{"model", m.scene_model}, {"file", s.ok() ? m.scene_file : ""}};
    if (s.ok()) {
      j["output"] = vision::to_string(s.fit.output);
      j["t_frame_s"] = s.t_frame_s;
      j["frame_impact"] = s.frame_index;
      j["width"] = s.depth_m.cols;
      j["height"] = s.depth_m.rows;
      j["scale"] = s.fit.scale;
      j["shift_inv_m"] = s.fit.shift;
      j["impacts"] = s.impacts;
      j["anchors_used"] = s.fit.anchors_used;
      j["outliers"] = s.fit.outliers;
      j["median_rel_residual"] = std::isfinite(s.fit.median_rel_residual)
                                     ? nlohmann::json(s.fit.median_rel_residual)
                                     : nlohmann::json();
    } else {
      j["reason"] = s.reason;
    }
    root["scene_depth"] = j;
  }
  write_text_file_atomic(path, root.dump(2) + "\n");
}

void write_measurement_csv(const fs::path& path, const Measurement& m) {
  io::CsvWriter csv({"event", "index", "fps", "method", "t_video_s", "t_audio_s", "depth_m",
                     "uncertainty_m", "box_x", "box_y", "box_w", "box_h", "quality", "reason"});
  auto opt = [](const std::optional<double>& v) {
    return v ? strprintf("%.9g", *v) : std::string();
  };
  for (const MeasuredEvent& e : m.events)
    csv.add_row({e.event, std::to_string(e.index), std::to_string(e.fps), e.method,
                 opt(e.t_video_s), opt(e.t_audio_s), opt(e.depth_m),
                 strprintf("%.6g", e.uncertainty_m), std::to_string(e.box[0]),
                 std::to_string(e.box[1]), std::to_string(e.box[2]), std::to_string(e.box[3]),
                 e.quality, e.reason});
  csv.save(path);
}

std::string measurement_table(const Measurement& m) {
  std::ostringstream o;
  o << m.clip << ": " << m.impacts << " impact(s)";
  if (m.flashes > 0) o << ", " << m.flashes << " flash(es)";
  o << "; temperature " << strprintf("%.1f", m.temperature_c) << " °C (" << m.temperature_source
    << "), speed of sound " << strprintf("%.1f", m.speed_of_sound_mps)
    << " m/s; audio-video offset " << strprintf("%.2f", m.av_offset_s * 1e3) << " ms ("
    << m.offset_source << ")\n";
  if (m.scene && m.scene->ok()) {
    const SceneDepth& s = *m.scene;
    o << "scene depth: " << s.depth_m.cols << "x" << s.depth_m.rows << " map of the frame at "
      << strprintf("%.4f", s.t_frame_s) << " s, anchored on " << s.fit.anchors_used << " impact(s)"
      << (s.fit.outliers ? " (" + std::to_string(s.fit.outliers) + " outlier(s))" : "")
      << (s.fit.anchors_used > 1
              ? ", median misfit " + strprintf("%.1f", 100 * s.fit.median_rel_residual) + " %"
              : "")
      << "\n";
  }
  if (m.events.empty()) return o.str();
  o << "event   index  fps  method   t_video_s  t_audio_s  depth_m   ±m     quality  box / "
       "reason\n";
  auto cell = [](const std::optional<double>& v, const char* f) {
    return v ? strprintf(f, *v) : std::string("—");
  };
  for (const MeasuredEvent& e : m.events) {
    char line[256];
    std::snprintf(line, sizeof line, "%-7s %-6d %-4d %-8s %-10s %-10s %-9s %-6s %-8s ",
                  e.event.c_str(), e.index, e.fps, e.method.c_str(),
                  cell(e.t_video_s, "%.4f").c_str(), cell(e.t_audio_s, "%.4f").c_str(),
                  cell(e.depth_m, "%.2f").c_str(),
                  e.depth_m ? strprintf("%.2f", e.uncertainty_m).c_str() : "—",
                  e.quality.empty() ? "—" : e.quality.c_str());
    o << line;
    if (e.depth_m)
      o << e.box[0] << "," << e.box[1] << "," << e.box[2] << "," << e.box[3] << "\n";
    else
      o << e.reason << "\n";
  }
  return o.str();
}

}  // namespace fbd::infer
