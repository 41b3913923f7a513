// How well the clip chain's first stage finds impact sounds: every clip of a
// simulated dataset, its onsets (fbd::clip::find_impacts) against the truth's
// audible arrivals. A clip is found when an onset lies within the match
// window of an audible arrival of its main object; an onset near no audible
// arrival and no distractor sound is a false onset. Writes onsets.csv (one
// row per clip), candidates.csv (one row per onset: the nearest sound and its
// signed distance) and prints a summary line.
//   impact_onsets_accuracy <dataset> <out_dir> [highpass=HZ|auto] [gain_db=1] [climb_db=15]
//   [bands=0|1] [separation_ms=20] [match_ms=20]
// bands=0 leaves out the octave-band onsets (audio/band_onsets.h).
// highpass=auto is the quiet-part choice (fbd-build-dataset --onset-highpass quiet-part).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "fbd/audio/first_arrival.h"
#include "fbd/clip/impacts.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/io/csv.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/truth.h"

namespace fs = std::filesystem;
using namespace fbd;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s <dataset> <out_dir> [highpass=HZ|auto] [gain_db=1] [climb_db=15] "
                 "[bands=0|1] [separation_ms=20] [match_ms=20]\n",
                 argv[0]);
    return 2;
  }
  log::set_level(log::Level::kWarn);
  const fs::path data = argv[1], out = argv[2];
  clip::ImpactOptions o;
  double match_s = 0.020;
  bool refine = false;  // each onset refined to its first arrival (audio/first_arrival.h)
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("highpass=", 0) == 0) {
      const std::string v = a.substr(9);
      if (v == "auto")
        o.onset.highpass = audio::HighpassChoice::kFromQuietPart;
      else
        o.onset.highpass = audio::HighpassChoice::kFixed, o.onset.highpass_hz = std::stod(v);
    } else if (a.rfind("gain_db=", 0) == 0) {
      o.onset.max_noise_gain_db = std::stod(a.substr(8));
    } else if (a.rfind("climb_db=", 0) == 0) {
      o.onset.climb_db = std::stod(a.substr(9));
    } else if (a == "bands=0" || a == "bands=1") {
      o.onset.band_onsets = a == "bands=1";
    } else if (a.rfind("separation_ms=", 0) == 0) {
      o.onset.min_separation_s = std::stod(a.substr(14)) / 1e3;
    } else if (a == "arrival=1") {
      refine = true;
    } else if (a.rfind("match_ms=", 0) == 0) {
      match_s = std::stod(a.substr(9)) / 1e3;
    } else {
      std::fprintf(stderr, "error: %s: unknown option\n", a.c_str());
      return 2;
    }
  }
  fs::create_directories(out);
  const io::Manifest m = io::read_manifest(data / "manifest.csv");
  std::ofstream csv(out / "onsets.csv");
  csv << "clip_id,first_kind,sound,onsets,found,false_onsets,onset_error_ms,highpass_hz\n";
  std::ofstream candidates(out / "candidates.csv");
  candidates << "clip_id,t_onset_s,strength_db,confidence,nearest,nearest_ms\n";
  int clips = 0, missed = 0, false_total = 0;
  std::vector<double> errors_ms;                       // of the found clips' nearest onsets
  std::map<std::string, std::pair<int, int>> by_kind;  // kind → (clips, missed)
  for (const auto& e : m.entries) {
    const io::ClipTruth t = io::read_truth(data / "truth" / (e.clip_id + ".json"));
    io::AudioTrack track;
    try {
      track = io::MediaReader(m.resolve(e.video)).read_audio(48000);
    } catch (const Error& x) {
      std::fprintf(stderr, "error: %s: %s\n", e.clip_id.c_str(), x.what());
      continue;
    }
    clip::Impacts found = clip::find_impacts(track, o);
    if (refine) {
      std::vector<audio::ImpactOnset> refined = found.onsets;
      for (size_t i = 0; i < refined.size(); ++i) {
        audio::FirstArrivalOptions fa;
        fa.highpass_hz = found.onsets[i].highpass_hz;
        const double earliest_s = i > 0 ? found.onsets[i - 1].t_peak_s + 0.005 : -1e300;
        const audio::FirstArrival a =
            audio::pick_first_arrival(track, found.onsets[i], earliest_s, fa);
        refined[i].t_onset_s = a.t_arrival_s;
      }
      found.onsets = refined;
    }
    std::vector<double> arrivals, main_arrivals;
    // Every sound an onset can be near: the main object's, the others', the distractors'.
    std::vector<std::pair<double, const char*>> sounds;
    for (const auto& ev : t.events)
      if (ev.audible) sounds.emplace_back(ev.t_audio_arrival_s, ev.body == 0 ? "main" : "other");
    for (const auto& d : t.distractor_sounds)
      sounds.emplace_back(d.t_audio_arrival_s, "distractor");
    std::string first_kind, sound;
    for (const auto& ev : t.events) {
      if (!ev.audible) continue;
      arrivals.push_back(ev.t_audio_arrival_s);
      if (ev.body == 0) {
        main_arrivals.push_back(ev.t_audio_arrival_s);
        if (first_kind.empty()) first_kind = ev.kind, sound = ev.sound;
      }
    }
    for (const auto& d : t.distractor_sounds) arrivals.push_back(d.t_audio_arrival_s);
    auto near = [&](double t, const std::vector<double>& ts) {
      double best = 1e9;
      for (double a : ts) best = std::min(best, std::abs(t - a));
      return best;
    };
    bool hit = false;
    int false_onsets = 0;
    double err = 1e9;
    for (const auto& on : found.onsets) {
      const std::pair<double, const char*>* nearest = nullptr;
      for (const auto& snd : sounds)
        if (!nearest ||
            std::abs(on.t_onset_s - snd.first) < std::abs(on.t_onset_s - nearest->first))
          nearest = &snd;
      candidates << e.clip_id << ',' << on.t_onset_s << ',' << on.strength_db << ','
                 << on.confidence << ',' << (nearest ? nearest->second : "none") << ','
                 << (nearest ? 1e3 * (on.t_onset_s - nearest->first) : 0.0) << '\n';
      const double d = near(on.t_onset_s, main_arrivals);
      if (d <= match_s) hit = true, err = std::min(err, d);
      if (near(on.t_onset_s, arrivals) > match_s) ++false_onsets;
    }
    ++clips;
    missed += !hit;
    if (hit) errors_ms.push_back(1e3 * err);
    false_total += false_onsets;
    auto& k = by_kind[first_kind.empty() ? "none" : first_kind];
    ++k.first;
    k.second += !hit;
    csv << e.clip_id << ',' << first_kind << ',' << sound << ',' << found.onsets.size() << ','
        << (hit ? 1 : 0) << ',' << false_onsets << ',' << (hit ? 1e3 * err : -1) << ','
        << found.highpass_hz << '\n';
  }
  std::printf("clips %d, impact not found %d (%.1f%%), false onsets %d (%.2f per clip)", clips,
              missed, clips ? 100.0 * missed / clips : 0.0, false_total,
              clips ? static_cast<double>(false_total) / clips : 0.0);
  std::sort(errors_ms.begin(), errors_ms.end());
  auto at = [&](double q) {
    return errors_ms.empty() ? 0.0 : errors_ms[static_cast<size_t>(q * (errors_ms.size() - 1))];
  };
  std::printf("; onset error median %.2f ms, p90 %.2f ms", at(0.5), at(0.9));
  for (const auto& [kind, n] : by_kind)
    std::printf("; %s %d/%d missed", kind.c_str(), n.second, n.first);
  std::printf("\n");
  return 0;
}
