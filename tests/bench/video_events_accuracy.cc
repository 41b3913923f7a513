// Accuracy of the video event stage on a simulated dataset: every clip at
// 240/120/60/30 fps (every 1st/2nd/4th/8th frame of a 240 fps capture),
// detected contact times against the truth. Writes errors.csv and
// protocol.csv (the study's check: lower rates against the 240 fps estimate).
//   video_events_accuracy <dataset> <out_dir> [flow_backend] [dis_preset]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "../vision/sim_clip.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/vision/video_events.h"

namespace fs = std::filesystem;
using namespace fbd;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <dataset> <out_dir> [flow] [dis_preset]\n", argv[0]);
    return 2;
  }
  try {
    const fs::path dataset = argv[1], out = argv[2];
    fs::create_directories(out);
    vision::VideoEventOptions base;
    if (argc > 3) base.flow.backend = vision::parse_flow_backend(argv[3]);
    if (argc > 4) base.flow.dis_preset = argv[4];
    auto flow = vision::make_optical_flow(base.flow);
    const io::Manifest manifest = io::read_manifest(dataset / "manifest.csv");
    std::ofstream errors(out / "errors.csv"), protocol(out / "protocol.csv");
    errors << "clip,fps,rs_correction,material,motion,object,distance_m,event,kind,t_true_s,"
              "detected,t_video_s,error_ms,uncertainty_ms,quality,frame_before,frame_after,"
              "flow_backend,reason\n";
    protocol << "clip,fps,material,motion,event,t_240_s,t_fps_s,diff_ms,truth_error_ms\n";
    for (const auto& entry : manifest.entries) {
      const vision::testing::SimClip full = vision::testing::load_sim_clip(dataset, entry, 1);
      const auto& truth = full.truth;
      std::map<int, double> at_240;  // truth event index → 240 fps estimate
      for (int fps : {240, 120, 60, 30}) {
        const int step = std::max(1, static_cast<int>(std::lround(truth.fps / fps)));
        std::vector<vision::ObjectFrame> frames;
        for (size_t k = 0; k < full.frames.size(); k += step) frames.push_back(full.frames[k]);
        for (bool rs : {true, false}) {
          if (!rs && fps != 240 && fps != 30) continue;
          vision::VideoEventOptions o = base;
          o.fine.readout_s = rs ? truth.readout_s : 0.0;
          o.fine.exposure_s = truth.exposure_s;
          const vision::VideoEventResult r = vision::detect_video_events(frames, *flow, o);
          const double period = static_cast<double>(step) / truth.fps;
          for (size_t ti = 0; ti < truth.events.size(); ++ti) {
            const auto& te = truth.events[ti];
            // The detection nearest this contact, within one frame period.
            const vision::VideoEvent* best = nullptr;
            for (const auto& ev : r.events)
              if (std::abs(ev.t_video_s - te.t_contact_s) < period &&
                  (!best || std::abs(ev.t_video_s - te.t_contact_s) <
                                std::abs(best->t_video_s - te.t_contact_s)))
                best = &ev;
            char line[1024];
            const std::string reason = best ? "" : (r.found() ? "no detection near it" : r.reason);
            std::string safe = reason;
            for (char& ch : safe)
              if (ch == ',' || ch == '"') ch = ';';
            std::snprintf(line, sizeof line,
                          "%s,%d,%d,%s,%s,%s,%.3f,%zu,%s,%.6f,%d,%.6f,%.4f,%.4f,%s,%d,%d,%s,%s\n",
                          entry.clip_id.c_str(), fps, rs ? 1 : 0, entry.material.c_str(),
                          entry.motion.c_str(), entry.object.c_str(), te.distance_m, ti,
                          te.kind.c_str(), te.t_contact_s, best ? 1 : 0,
                          best ? best->t_video_s : NAN,
                          best ? 1e3 * (best->t_video_s - te.t_contact_s) : NAN,
                          best ? 1e3 * best->uncertainty_s : NAN,
                          best ? vision::to_string(best->quality).c_str() : "",
                          best ? best->frame_before * step : -1,
                          best ? best->frame_after * step : -1,
                          vision::to_string(flow->backend()).c_str(), safe.c_str());
            errors << line;
            if (!rs || !best) continue;
            if (fps == 240) {
              at_240[static_cast<int>(ti)] = best->t_video_s;
            } else if (at_240.count(static_cast<int>(ti))) {
              std::snprintf(line, sizeof line, "%s,%d,%s,%s,%zu,%.6f,%.6f,%.4f,%.4f\n",
                            entry.clip_id.c_str(), fps, entry.material.c_str(),
                            entry.motion.c_str(), ti, at_240[static_cast<int>(ti)],
                            best->t_video_s, 1e3 * (best->t_video_s - at_240[static_cast<int>(ti)]),
                            1e3 * (best->t_video_s - te.t_contact_s));
              protocol << line;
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
