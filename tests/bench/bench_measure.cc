// fbd-measure's speed: the wall time of the physics method on one clip
// (infer::measure, as the command runs it after its start-up) against the
// floor measured alternately in the same run: decoding every frame of the
// same clip to BGR and its audio track, which anything that looks at the
// whole recording pays. The aim is at most 1.5× the floor for a 2 s
// 1280×720 240 fps clip on 2 cores. The per-stage split says where the time
// goes; the process start-up (loading the shared libraries) is timed apart
// by scripts/bench-measure.sh, since it is the same for every clip.
// With --command=FBD_MEASURE it also times the command itself on the clip,
// as a user runs it: a fresh process, whose start-up and first touches of
// memory the in-process runs (which reuse the heap of the runs before) do
// not pay.
//
//   bench_measure [--clip=FILE] [--reps=N] [--width=W --height=H --fps=F --duration-s=S]
//                 [--command=FILE] [--markdown=FILE]
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "fbd/core/log.h"
#include "fbd/core/threads.h"
#include "fbd/infer/measure.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/sim_config.h"
#include "fbd/tool/memory_policy.h"

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

bool starts_with(const std::string& a, const char* prefix, std::string* value) {
  const std::string p(prefix);
  if (a.compare(0, p.size(), p) != 0) return false;
  *value = a.substr(p.size());
  return true;
}

struct Options {
  fs::path clip;
  int reps = 3;
  int width = 1280, height = 720;
  double fps = 240, duration_s = 2.0;
  fs::path markdown;
  fs::path command;
};

// One simulated impact clip of the asked size (the tiny profile otherwise).
fs::path simulate_clip(const Options& o, const fs::path& dir) {
  fbd::sim::SimulationConfig s = fbd::sim::simulation_profile("tiny");
  s.out = dir;
  s.clips = 1;
  s.width = o.width;
  s.height = o.height;
  s.fps = o.fps;
  s.duration_s = o.duration_s;
  s.multi_collision_share = 0;
  s.human_motion_share = 0;
  s.lidar = false;
  fs::remove_all(dir);
  const auto summary = fbd::sim::simulate_dataset(s);
  if (!summary.failed.empty()) throw std::runtime_error("simulation failed: " + summary.failed[0]);
  const fbd::io::Manifest m = fbd::io::read_manifest(dir / "manifest.csv");
  return m.resolve(m.entries.at(0).video);
}

double decode_floor_s(const fs::path& clip) {
  const auto t = Clock::now();
  fbd::io::MediaReader reader(clip);
  size_t frames = 0;
  reader.for_each_frame([&](fbd::io::VideoFrame&) {
    ++frames;
    return true;
  });
  const auto audio = reader.read_audio(48000);
  if (frames == 0 || audio.samples.empty()) throw std::runtime_error("nothing decoded");
  return since(t);
}

extern "C" char** environ;

// Wall time of `command --method physics --quiet CLIP` as its own process.
double command_s(const fs::path& command, const fs::path& clip) {
  const std::string exe = command.string(), c = clip.string();
  std::vector<std::string> args = {exe, "--method", "physics", "--quiet", c};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  const auto t = Clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot run " + exe);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(exe + " failed on " + c);
  return since(t);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    if (starts_with(a, "--clip=", &v)) {
      o.clip = v;
    } else if (starts_with(a, "--reps=", &v)) {
      o.reps = std::max(1, std::stoi(v));
    } else if (starts_with(a, "--width=", &v)) {
      o.width = std::stoi(v);
    } else if (starts_with(a, "--height=", &v)) {
      o.height = std::stoi(v);
    } else if (starts_with(a, "--fps=", &v)) {
      o.fps = std::stod(v);
    } else if (starts_with(a, "--duration-s=", &v)) {
      o.duration_s = std::stod(v);
    } else if (starts_with(a, "--command=", &v)) {
      o.command = v;
    } else if (starts_with(a, "--markdown=", &v)) {
      o.markdown = v;
    } else {
      std::cerr << "usage: bench_measure [--clip=FILE] [--reps=N] [--width=W --height=H "
                   "--fps=F --duration-s=S] [--command=FILE] [--markdown=FILE]\n";
      return 2;
    }
  }
  fbd::log::set_level(fbd::log::Level::kError);
  fbd::tool::retain_freed_memory();  // as every command does (tool::Command)
  const fs::path scratch =
      fs::temp_directory_path() / ("fbd_bench_measure_" + std::to_string(::getpid()));
  try {
    const fs::path clip = o.clip.empty() ? simulate_clip(o, scratch) : o.clip;
    const fbd::io::MediaInfo info = fbd::io::probe_media(clip);
    fbd::infer::MeasureConfig c;
    c.clip = clip;
    c.method = "physics";
    decode_floor_s(clip);  // warm the file cache and the codecs
    std::vector<double> floor_s, measure_s, process_s;
    std::map<std::string, std::vector<double>> stages;
    std::vector<std::string> stage_order;
    size_t events = 0;
    for (int r = 0; r < o.reps; ++r) {
      floor_s.push_back(decode_floor_s(clip));
      if (!o.command.empty()) process_s.push_back(command_s(o.command, clip));
      const auto t = Clock::now();
      const fbd::infer::Measurement m = fbd::infer::measure(c, false);
      measure_s.push_back(since(t));
      events = m.events.size();
      stage_order.clear();
      for (const auto& [name, s] : m.stage_seconds) {
        stages[name].push_back(s);
        stage_order.push_back(name);
      }
    }
    const double f = median(floor_s), t = median(measure_s);
    char line[512];
    std::string md =
        "| clip | frames | decode floor (s) | measuring, in process (s) | ratio | "
        "fbd-measure as a command (s) | ratio | events |\n|---|---|---|---|---|---|---|---|\n";
    std::string as_command = "— | —";
    if (!process_s.empty()) {
      const double p = median(process_s);
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.3f | %.2f×", p, p / f);
      as_command = cell;
    }
    std::snprintf(line, sizeof line,
                  "| %dx%d, %.0f fps, %.2f s | %lld | %.3f | %.3f | %.2f× | %s | %zu |\n",
                  info.video->width, info.video->height, info.video->nominal_frame_rate.to_double(),
                  info.duration_s, static_cast<long long>(info.video->frame_count), f, t, t / f,
                  as_command.c_str(), events);
    md += line;
    md += "\nStages of the measurement (median of " + std::to_string(o.reps) + " runs, threads " +
          std::to_string(fbd::num_threads()) + "):\n\n| stage | s | share |\n|---|---|---|\n";
    for (const std::string& name : stage_order) {
      const double s = median(stages[name]);
      std::snprintf(line, sizeof line, "| %s | %.3f | %.0f %% |\n", name.c_str(), s,
                    100 * s / std::max(t, 1e-9));
      md += line;
    }
    std::cout << md;
    if (!o.markdown.empty()) std::ofstream(o.markdown) << md;
  } catch (const std::exception& e) {
    std::cerr << "bench_measure: " << e.what() << "\n";
    fs::remove_all(scratch);
    return 1;
  }
  fs::remove_all(scratch);
  return 0;
}
