// The clip chain as a new user meets it: every clip of a dataset with truth
// (any generator that writes truth/<id>.json and truth/<id>_mask.h5), run
// through fbd::clip::run_clip_chain at the clip's own frame rate with
// automatic masks, no rig and no distance (the largest-distance prior, as the
// measuring command runs it). Each impact window's chosen event is matched
// to the true contacts.
//   clip_chain_accuracy <dataset> <out_dir> [prior=max|known] [camera=none|truth]
//                       [masks=auto|truth] [track=auto|flow|centroid] [exact=0|1] [k=3]
//                       [log=debug]
//                       [refine=0|1] [interpolated_span_ms=MS] [sides=3,6,12]
//                       [window_s=S] [work_width=PX]
//                       [close_px=PX] [noise_sigmas=K] [rest_aware=0|1]
//                       [shadows=keep|drop] [bodies=N] [body_speed=R] [dump=DIR]
//                       [match_ms=5]
// masks=truth runs the chain behind the generator's own masks of the body heard
// (clip::TruthMasks), to tell the timing's errors from the masks'.
// track=, k= and exact=1 set FineOptions::track, k and masks_exact (exact=1 with
// masks=truth is how video_events_accuracy times the simulator's clips).
// refine=0 times on the masks' centroids instead of the registered object
// (VideoEventOptions::refine_positions); interpolated_span_ms= sets
// VideoEventOptions::max_interpolated_span_s (0: B-frames kept).
// camera=truth gives the stage the clip's true readout and exposure, as a rig
// file would (default none: an unknown camera, taken as global shutter).
// sides= sets the coarse stage's line lengths, window_s= the span decoded on
// each side of the prior, work_width=, close_px= and noise_sigmas= the
// segmentation's options (vision/moving_region.h); rest_aware=1 also decodes
// 0.6 s before each window and compares the frames with that scene
// (default 0: the window's median alone)
// and shadows=drop leaves cast shadows out of the masks (default keep). bodies=
// and body_speed= set how many moving bodies are followed and how fast another
// must move against the fastest (MovingRegionOptions::max_bodies,
// other_body_min_speed). dump=DIR writes, per
// window, a strip of frames around the key frame with our mask in red and the
// truth's body in green.
// A window belongs to the audible contact whose sound arrival lies within
// match_ms of its key onset. A contact is found when its window's event lies
// within one frame period of it; a window's event farther than a frame from
// every true contact is a false detection. Writes contacts.csv,
// windows.csv and summary.md (per frame rate: contacts found, median and p75
// error, false detections, mean mask IoU against the contact's own body; the
// IoU by object).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "fbd/clip/clip_chain.h"
#include "fbd/clip/truth_masks.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/stats.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/truth.h"
#include "fbd/vision/optical_flow.h"

namespace fs = std::filesystem;
using namespace fbd;

namespace {

struct TruthMasks {
  std::vector<uint8_t> labels;  // [frames, rows, cols], body index + 1
  io::Dims dims;
  std::vector<double> t_s;
  cv::Mat frame(size_t k) const {
    return cv::Mat(static_cast<int>(dims[1]), static_cast<int>(dims[2]), CV_8UC1,
                   const_cast<uint8_t*>(labels.data()) + k * dims[1] * dims[2]);
  }
};

TruthMasks read_masks(const fs::path& file) {
  TruthMasks m;
  if (!fs::exists(file)) return m;
  // Truth masks come from other writers too (the independent generator's
  // h5py writes HDF5 1.8's format, without metadata checksums).
  const io::H5Store store = io::H5Store::open_read(file, io::H5Checks::kAnyFormat);
  m.labels = store.read<uint8_t>("/mask", &m.dims);
  m.t_s = store.read<double>("/t_s");
  return m;
}

// Mean IoU of the window's masks against `body`'s truth over the frames where
// either is set (a missed frame counts 0); −1 without truth masks.
double window_iou(const clip::ContactWindow& w, const TruthMasks& truth, int body, double period) {
  if (truth.labels.empty()) return -1;
  double sum = 0;
  int frames = 0;
  for (size_t k = 0; k < w.frames.size(); ++k) {
    size_t best = 0;
    double best_dt = 1e9;
    for (size_t j = 0; j < truth.t_s.size(); ++j)
      if (std::abs(truth.t_s[j] - w.frames.t_s[k]) < best_dt)
        best_dt = std::abs(truth.t_s[j] - w.frames.t_s[k]), best = j;
    if (best_dt > 0.5 * period) continue;
    const cv::Mat own = truth.frame(best) == body + 1;
    const cv::Mat& ours = k < w.masks.masks.size() ? w.masks.masks[k] : cv::Mat();
    const bool have_ours = !ours.empty() && cv::countNonZero(ours) > 0;
    if (cv::countNonZero(own) == 0 && !have_ours) continue;
    sum += have_ours ? vision::mask_iou(ours, own) : 0.0;
    ++frames;
  }
  return frames ? sum / frames : -1;
}

struct RateSummary {
  int contacts = 0, heard = 0, found = 0, windows = 0, with_event = 0, false_events = 0;
  std::vector<double> abs_err_ms, iou;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Eight frames around the prior's key frame, our mask red, the truth green.
void dump_strip(const fs::path& file, const clip::ContactWindow& w, const TruthMasks& truth,
                int body) {
  const size_t key = w.frames.nearest_frame(w.prior.t_key_s());
  const size_t n = w.frames.size(), step = std::max<size_t>(1, n / 16);
  std::vector<cv::Mat> tiles;
  for (int j = -4; j < 4; ++j) {
    const long k = static_cast<long>(key) + j * static_cast<long>(step);
    if (k < 0 || k >= static_cast<long>(n)) continue;
    cv::Mat img = w.frames.bgr[k].clone();
    std::vector<std::vector<cv::Point>> c;
    if (k < static_cast<long>(w.masks.masks.size()) && !w.masks.masks[k].empty()) {
      cv::findContours(w.masks.masks[k].clone(), c, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      cv::drawContours(img, c, -1, {0, 0, 255}, 1);
    }
    for (size_t t = 0; t < truth.t_s.size(); ++t)
      if (std::abs(truth.t_s[t] - w.frames.t_s[k]) < 1e-3) {
        cv::findContours(truth.frame(t) == body + 1, c, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
        cv::drawContours(img, c, -1, {0, 255, 0}, 1);
        break;
      }
    tiles.push_back(img);
  }
  if (tiles.empty()) return;
  cv::Mat strip;
  cv::vconcat(tiles, strip);
  cv::imwrite(file.string(), strip);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s <dataset> <out_dir> [prior=max|known] [camera=none|truth] "
                 "[masks=auto|truth] [track=auto|flow|centroid] [exact=0|1] [k=3] [log=debug] "
                 "[refine=0|1] [interpolated_span_ms=MS] [sides=3,6,12] [window_s=S] "
                 "[work_width=PX] [close_px=PX] "
                 "[noise_sigmas=K] [rest_aware=0|1] [shadows=keep|drop] [bodies=N] [body_speed=R] "
                 "[dump=DIR] "
                 "[match_ms=5] [layers=N] [static_ratio=R]\n",
                 argv[0]);
    return 2;
  }
  log::set_level(log::Level::kWarn);
  const fs::path data = argv[1], out = argv[2];
  vision::TrackSource track_source = vision::TrackSource::kAuto;
  bool exact = false;
  int fine_k = vision::FineOptions{}.k;
  bool known = false, camera = false, truth_masks = false,
       refine = vision::VideoEventOptions{}.refine_positions;
  double interpolated_span_s = vision::VideoEventOptions{}.max_interpolated_span_s;
  double interpolated_step_px = vision::VideoEventOptions{}.max_interpolated_step_px;
  fs::path dump;
  std::vector<int> sides = vision::CoarseOptions{}.sides;
  vision::MovingRegionOptions region;
  region.rest_aware = false;  // the chain decodes no earlier frames unless asked
  const clip::ClipChainOptions chain_defaults;
  double window_s = chain_defaults.window_before_s;
  double match_s = 0.005;
  int layer_rounds = vision::RegistrationOptions{}.layer_rounds;
  double static_ratio = vision::RegistrationOptions{}.static_ratio;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "prior=max" || a == "prior=known") {
      known = a == "prior=known";
    } else if (a == "camera=none" || a == "camera=truth") {
      camera = a == "camera=truth";
    } else if (a == "masks=auto" || a == "masks=truth") {
      truth_masks = a == "masks=truth";
    } else if (a == "log=debug") {  // the stages' notes (why a window has no event)
      log::set_level(log::Level::kDebug);
    } else if (a.rfind("track=", 0) == 0) {  // the fine stage's track: auto, flow, centroid
      track_source = vision::parse_track_source(a.substr(6));
    } else if (a.rfind("k=", 0) == 0) {  // the fine stage's frames on each side
      fine_k = std::stoi(a.substr(2));
    } else if (a == "exact=0" || a == "exact=1") {  // the masks are taken as exact
      exact = a == "exact=1";
    } else if (a.rfind("interpolated_step_px=", 0) == 0) {  // ... for bodies this slow
      interpolated_step_px = std::stod(a.substr(21));
    } else if (a.rfind("interpolated_span_ms=", 0) == 0) {  // B-frames at the contact (0: kept)
      interpolated_span_s = std::stod(a.substr(21)) / 1e3;
    } else if (a == "refine=0" || a == "refine=1") {
      refine = a == "refine=1";
    } else if (a.rfind("dump=", 0) == 0) {
      dump = a.substr(5);
      fs::create_directories(dump);
    } else if (a.rfind("sides=", 0) == 0) {  // the coarse stage's line lengths, e.g. 3 or 3,6,12
      sides.clear();
      std::stringstream list(a.substr(6));
      for (std::string item; std::getline(list, item, ',');) sides.push_back(std::stoi(item));
    } else if (a.rfind("work_width=", 0) == 0) {  // segmentation options
      region.work_width = std::stoi(a.substr(11));
    } else if (a.rfind("close_px=", 0) == 0) {
      region.close_px = std::stoi(a.substr(9));
    } else if (a.rfind("window_s=", 0) == 0) {  // decoded before and after the prior's span
      window_s = std::stod(a.substr(9));
    } else if (a == "rest_aware=0" || a == "rest_aware=1") {  // the scene before the contact
      region.rest_aware = a == "rest_aware=1";
    } else if (a == "shadows=keep" || a == "shadows=drop") {
      region.drop_shadows = a == "shadows=drop";
    } else if (a.rfind("noise_sigmas=", 0) == 0) {
      region.noise_sigmas = std::stod(a.substr(13));
    } else if (a.rfind("layers=", 0) == 0) {  // registration: rounds keeping the moving pixels
      layer_rounds = std::stoi(a.substr(7));
    } else if (a.rfind("static_ratio=", 0) == 0) {
      static_ratio = std::stod(a.substr(13));
    } else if (a.rfind("bodies=", 0) == 0) {  // moving bodies followed (1: the fastest only)
      region.max_bodies = std::stoi(a.substr(7));
    } else if (a.rfind("body_speed=", 0) == 0) {  // another body's speed, of the fastest's
      region.other_body_min_speed = std::stod(a.substr(11));
    } else if (a.rfind("match_ms=", 0) == 0) {
      match_s = std::stod(a.substr(9)) / 1e3;
    } else {
      std::fprintf(stderr, "error: %s: unknown option (see the usage line)\n", a.c_str());
      return 2;
    }
  }
  fs::create_directories(out);
  const io::Manifest manifest = io::read_manifest(data / "manifest.csv");
  std::ofstream contacts(out / "contacts.csv"), windows(out / "windows.csv");
  contacts << "clip_id,fps,readout_s,exposure_s,object,material,motion,distance_m,event,body,kind,"
              "t_contact_s,heard,found,t_video_s,error_ms,reason\n";
  windows << "clip_id,fps,t_onset_s,contact,t_video_s,error_ms,false_event,mask_iou,reason\n";
  std::map<int, RateSummary> by_fps;
  std::map<std::string, std::vector<double>> iou_by_object;  // the manifest's object
  auto flow = vision::make_optical_flow({});
  const clip::AutomaticMasks masks(region);
  for (const auto& entry : manifest.entries) {
    try {
      const io::ClipTruth truth = io::read_truth(data / "truth" / (entry.clip_id + ".json"));
      const TruthMasks tm =
          truth.mask_file.empty() ? TruthMasks{} : read_masks(data / "truth" / truth.mask_file);
      const int fps = static_cast<int>(std::lround(truth.fps));
      const double period = 1.0 / truth.fps;
      io::MediaReader reader(data / entry.video);
      const io::AudioTrack track = reader.read_audio(48000);
      clip::ClipChainOptions o;
      o.speed_of_sound_mps = truth.speed_of_sound_mps;
      if (known) o.distance_m = truth.distance_m;
      o.timing.events.coarse.sides = sides;
      o.window_before_s = o.window_after_s = window_s;
      if (region.rest_aware) o.earlier_span_s = 0.6;  // the scene before each window
      o.timing.events.refine_positions = refine;
      o.timing.events.max_interpolated_span_s = interpolated_span_s;
      o.timing.events.max_interpolated_step_px = interpolated_step_px;
      o.timing.events.fine.track = track_source;
      o.timing.events.fine.masks_exact = exact;
      o.timing.events.fine.k = fine_k;
      o.timing.events.registration.layer_rounds = layer_rounds;
      o.timing.events.registration.static_ratio = static_ratio;
      if (camera) {
        o.timing.events.fine.readout_s = truth.readout_s;
        o.timing.events.fine.exposure_s = truth.exposure_s;
      }
      std::unique_ptr<clip::TruthMasks> drawn;
      if (truth_masks) {
        if (truth.mask_file.empty())
          throw_input_error(entry.clip_id, "masks=truth: the truth names no mask file");
        drawn = std::make_unique<clip::TruthMasks>(data / "truth" / truth.mask_file, truth.events);
      }
      const clip::ClipChainResult r = run_clip_chain(
          reader, track, drawn ? static_cast<const clip::MaskSource&>(*drawn) : masks, *flow, o);
      RateSummary& s = by_fps[fps];
      // Which window (if any) belongs to each audible contact.
      std::vector<int> window_of(truth.events.size(), -1);
      for (size_t wi = 0; wi < r.windows.size(); ++wi) {
        const clip::ContactWindow& w = r.windows[wi];
        int contact = -1;
        for (size_t e = 0; e < truth.events.size(); ++e) {
          const auto& te = truth.events[e];
          const double d = std::abs(te.t_audio_arrival_s - w.impact.t_onset_s());
          if (te.audible && d < match_s &&
              (contact < 0 ||
               d < std::abs(truth.events[contact].t_audio_arrival_s - w.impact.t_onset_s())))
            contact = static_cast<int>(e);
        }
        if (contact >= 0 && window_of[contact] < 0) window_of[contact] = static_cast<int>(wi);
        const vision::VideoEvent* ev = w.rates.empty() ? nullptr : w.rates[0].event();
        double err_ms = NAN;
        bool false_event = false;
        if (ev) {
          double nearest = 1e9;
          for (const auto& te : truth.events)
            if (std::abs(ev->t_video_s - te.t_contact_s) < std::abs(nearest))
              nearest = ev->t_video_s - te.t_contact_s;
          false_event = std::abs(nearest) > period;
          err_ms = 1e3 * nearest;
          ++s.with_event;
          s.false_events += false_event;
        }
        ++s.windows;
        const int body = contact >= 0 ? truth.events[contact].body : 0;
        const double iou = window_iou(w, tm, body, period);
        if (iou >= 0) s.iou.push_back(iou), iou_by_object[entry.object].push_back(iou);
        const std::string reason = w.rates.empty() ? "" : w.rates[0].choice.reason;
        if (!dump.empty())
          dump_strip(dump / (entry.clip_id + "_" + std::to_string(wi) + ".png"), w, tm, body);
        windows << entry.clip_id << ',' << fps << ',' << w.impact.t_onset_s() << ',' << contact
                << ',' << (ev ? ev->t_video_s : NAN) << ',' << err_ms << ',' << false_event << ','
                << iou << ',' << io::CsvWriter::quote(reason) << '\n';
      }
      for (size_t e = 0; e < truth.events.size(); ++e) {
        const auto& te = truth.events[e];
        if (!te.audible) continue;
        ++s.contacts;
        const int wi = window_of[e];
        const vision::VideoEvent* ev =
            wi >= 0 && !r.windows[wi].rates.empty() ? r.windows[wi].rates[0].event() : nullptr;
        const bool found = ev && std::abs(ev->t_video_s - te.t_contact_s) <= period;
        s.heard += wi >= 0;
        s.found += found;
        if (found) s.abs_err_ms.push_back(1e3 * std::abs(ev->t_video_s - te.t_contact_s));
        std::string reason;
        if (wi < 0)
          reason = "no impact window for its sound";
        else if (!ev)
          reason = r.windows[wi].rates.empty() ? "" : r.windows[wi].rates[0].choice.reason;
        else if (!found)
          reason = "event more than a frame away";
        contacts << entry.clip_id << ',' << fps << ',' << truth.readout_s << ',' << truth.exposure_s
                 << ',' << entry.object << ',' << entry.material << ',' << entry.motion << ','
                 << te.distance_m << ',' << e << ',' << te.body << ',' << te.kind << ','
                 << te.t_contact_s << ',' << (wi >= 0) << ',' << found << ','
                 << (ev ? ev->t_video_s : NAN) << ','
                 << (ev ? 1e3 * (ev->t_video_s - te.t_contact_s) : NAN) << ','
                 << io::CsvWriter::quote(reason) << '\n';
      }
      std::fprintf(stderr, "%s: %d fps, %zu windows\n", entry.clip_id.c_str(), fps,
                   r.windows.size());
    } catch (const Error& e) {
      std::fprintf(stderr, "error: %s: %s\n", entry.clip_id.c_str(), e.what());
    }
  }
  std::ofstream md(out / "summary.md");
  md << "# Clip chain on " << data.filename().string()
     << " (prior: " << (known ? "known distance" : "largest distance, no distance given")
     << (truth_masks ? "; the generator's masks" : "; automatic masks")
     << (exact ? " taken as exact; " : "; ") << (camera ? "true readout and exposure" : "no rig")
     << ")\n\n"
     << "| fps | contacts | heard | found (of heard) | median err ms | p75 err ms | windows | "
        "false events | mean mask IoU |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [fps, s] : by_fps) {
    md << "| " << fps << " | " << s.contacts << " | " << s.heard << " | " << s.found << " ("
       << fmt("%.0f", s.heard ? 100.0 * s.found / s.heard : 0.0) << " %) | "
       << (s.abs_err_ms.empty() ? "–" : fmt("%.3f", median(s.abs_err_ms))) << " | "
       << (s.abs_err_ms.empty() ? "–" : fmt("%.3f", percentile(s.abs_err_ms, 75))) << " | "
       << s.windows << " | " << s.false_events << " ("
       << fmt("%.0f", s.windows ? 100.0 * s.false_events / s.windows : 0.0) << " %) | "
       << (s.iou.empty() ? "–" : fmt("%.3f", mean(s.iou))) << " |\n";
  }
  md << "\n| object | windows | mean mask IoU |\n|---|---|---|\n";
  for (const auto& [object, v] : iou_by_object)
    md << "| " << object << " | " << v.size() << " | " << fmt("%.3f", mean(v)) << " |\n";
  md.close();
  std::ifstream in(out / "summary.md");
  std::printf("%s", std::string(std::istreambuf_iterator<char>(in), {}).c_str());
  return 0;
}
