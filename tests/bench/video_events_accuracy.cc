// Accuracy of the video event stage on a simulated dataset: every clip at
// 240/120/60/30 fps (every 1st/2nd/4th/8th frame of a 240 fps capture),
// detected contact times against the truth. Writes errors.csv and
// protocol.csv (the study's check: lower rates against the 240 fps estimate).
//   video_events_accuracy <dataset> <out_dir> [flow_backend] [dis_preset] [fit=…] [track=…] [k=…]
//   [soft=0|1] [exact=0|1] [fps=30,240]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "../vision/sim_clip.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/io/csv.h"
#include "fbd/vision/video_events.h"

namespace fs = std::filesystem;
using namespace fbd;

namespace {

// One errors.csv row for a true contact (the detection nearest it within one
// frame period), and at rates below 240 fps a protocol.csv row against the
// 240 fps estimate.
void write_rows(const io::ManifestEntry& entry, const io::TruthEvent& te, size_t ti, int fps,
                bool rs, int step, double period, int frames_around,
                const vision::VideoEventResult& r, vision::FlowBackend backend,
                std::ofstream& errors, std::ofstream& protocol, std::map<int, double>& at_240) {
  const vision::VideoEvent* best = nullptr;
  for (const auto& ev : r.events)
    if (std::abs(ev.t_video_s - te.t_contact_s) < period &&
        (!best ||
         std::abs(ev.t_video_s - te.t_contact_s) < std::abs(best->t_video_s - te.t_contact_s)))
      best = &ev;
  const std::string reason =
      io::CsvWriter::quote(best ? "" : (r.found() ? "no detection near it" : r.reason));
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "%s,%d,%d,%s,%s,%s,%.3f,%zu,%d,%s,%d,%.6f,%d,%.6f,%.4f,%.4f,%s,%d,%d,%s,%s\n",
      entry.clip_id.c_str(), fps, rs ? 1 : 0, entry.material.c_str(), entry.motion.c_str(),
      entry.object.c_str(), te.distance_m, ti, te.body, te.kind.c_str(), frames_around,
      te.t_contact_s, best ? 1 : 0, best ? best->t_video_s : NAN,
      best ? 1e3 * (best->t_video_s - te.t_contact_s) : NAN, best ? 1e3 * best->uncertainty_s : NAN,
      best ? vision::to_string(best->quality).c_str() : "", best ? best->frame_before * step : -1,
      best ? best->frame_after * step : -1, vision::to_string(backend).c_str(), reason.c_str());
  errors << line;
  if (!rs || !best) return;
  const int key = static_cast<int>(ti);
  if (fps == 240) {
    at_240[key] = best->t_video_s;
  } else if (at_240.count(key)) {
    std::snprintf(line, sizeof line, "%s,%d,%s,%s,%zu,%.6f,%.6f,%.4f,%.4f\n", entry.clip_id.c_str(),
                  fps, entry.material.c_str(), entry.motion.c_str(), ti, at_240[key],
                  best->t_video_s, 1e3 * (best->t_video_s - at_240[key]),
                  1e3 * (best->t_video_s - te.t_contact_s));
    protocol << line;
  }
}

// "30,240" → {30, 240}: rates of the 240 fps capture to measure.
std::vector<int> parse_rates(const std::string& list) {
  std::vector<int> rates;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    const int fps = std::atoi(item.c_str());
    if (fps != 240 && fps != 120 && fps != 60 && fps != 30)
      throw_input_error("fps=" + list, "rates must be among 240, 120, 60, 30");
    rates.push_back(fps);
  }
  return rates;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <dataset> <out_dir> [flow] [dis_preset]\n", argv[0]);
    return 2;
  }
  try {
    const fs::path dataset = argv[1], out = argv[2];
    fs::create_directories(out);
    vision::VideoEventOptions base;
    std::vector<int> rates = {240, 120, 60, 30};
    base.fine.masks_exact = true;  // the simulator's truth masks
    if (argc > 3) base.flow.backend = vision::parse_flow_backend(argv[3]);
    if (argc > 4) base.flow.dis_preset = argv[4];
    for (int a = 5; a < argc; ++a) {
      const std::string arg = argv[a];
      const size_t eq = arg.find('=');
      const std::string key = arg.substr(0, eq),
                        value = eq == std::string::npos ? "" : arg.substr(eq + 1);
      if (key == "fit")
        base.fine.fit = vision::parse_fit_model(value);
      else if (key == "track")
        base.fine.track = vision::parse_track_source(value);
      else if (key == "k")
        base.fine.k = std::stoi(value);
      else if (key == "soft")
        base.fine.find_dwell = value == "1";
      else if (key == "exact")
        base.fine.masks_exact = value == "1";
      else if (key == "fps")  // a subset of the rates, for quick checks
        rates = parse_rates(value);
      else
        throw_input_error(arg, "unknown option (fit=, track=, k=, soft=, exact=, fps=)");
    }
    auto flow = vision::make_optical_flow(base.flow);
    const io::Manifest manifest = io::read_manifest(dataset / "manifest.csv");
    std::ofstream errors(out / "errors.csv"), protocol(out / "protocol.csv");
    std::ofstream detections(out / "detections.csv");  // every detection and skipped window
    detections << "clip,fps,rs_correction,body,t_video_s,frame_before,frame_after,quality,track,"
                  "fit,soft_contact,rests_after,note\n";
    errors << "clip,fps,rs_correction,material,motion,object,distance_m,event,body,kind,frames_"
              "around,t_true_s,"
              "detected,t_video_s,error_ms,uncertainty_ms,quality,frame_before,frame_after,"
              "flow_backend,reason\n";
    protocol << "clip,fps,material,motion,event,t_240_s,t_fps_s,diff_ms,truth_error_ms\n";
    for (const auto& entry : manifest.entries) {
      const vision::testing::SimClip full = vision::testing::load_sim_clip(dataset, entry, 1);
      const auto& truth = full.truth;
      std::map<int, double> at_240;  // truth event index → 240 fps estimate
      std::vector<int> bodies;       // each body is timed on its own mask
      for (const auto& te : truth.events)
        if (std::find(bodies.begin(), bodies.end(), te.body) == bodies.end())
          bodies.push_back(te.body);
      for (int fps : rates) {
        const int step = std::max(1, static_cast<int>(std::lround(truth.fps / fps)));
        const double period = static_cast<double>(step) / truth.fps;
        for (int body : bodies) {
          const std::vector<vision::ObjectFrame> all =
              full.labels.empty() ? full.frames : vision::testing::body_frames(full, body);
          std::vector<vision::ObjectFrame> frames;
          for (size_t k = 0; k < all.size(); k += step) frames.push_back(all[k]);
          for (bool rs : {true, false}) {
            if (!rs && fps != 240 && fps != 30) continue;
            vision::VideoEventOptions o = base;
            o.fine.readout_s = rs ? truth.readout_s : 0.0;
            o.fine.exposure_s = truth.exposure_s;
            const vision::VideoEventResult r = vision::detect_video_events(frames, *flow, o);
            for (const auto& ev : r.events)
              detections << entry.clip_id << ',' << fps << ',' << rs << ',' << body << ','
                         << ev.t_video_s << ',' << ev.frame_before * step << ','
                         << ev.frame_after * step << ',' << vision::to_string(ev.quality) << ','
                         << vision::to_string(ev.track) << ',' << vision::to_string(ev.fit) << ','
                         << ev.soft_contact << ',' << ev.rests_after << ",\n";
            for (const std::string& note : r.skipped) {
              detections << entry.clip_id << ',' << fps << ',' << rs << ',' << body << ",,,,,,,,,"
                         << io::CsvWriter::quote(note) << '\n';
            }
            if (!r.found())
              detections << entry.clip_id << ',' << fps << ',' << rs << ',' << body << ",,,,,,,,,"
                         << io::CsvWriter::quote(r.reason) << '\n';
            for (size_t ti = 0; ti < truth.events.size(); ++ti) {
              const auto& te = truth.events[ti];
              if (te.body != body) continue;
              // Frames of this rate on the shorter side of the contact (k = 3 needs 3).
              int before = 0, after = 0;
              for (const auto& f : frames) (f.t_s < te.t_contact_s ? before : after) += 1;
              write_rows(entry, te, ti, fps, rs, step, period, std::min(before, after), r,
                         flow->backend(), errors, protocol, at_240);
            }
          }
        }
      }
      log::info(entry.clip_id, " done");
    }
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exit_code();
  }
}
