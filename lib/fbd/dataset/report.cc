#include "fbd/dataset/report.h"

#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

#include "fbd/core/atomic_file.h"
#include "fbd/io/csv.h"

namespace fbd::dataset {
namespace {
std::string num(double v, const char* fmt = "%.4f") {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}
double to_d(const std::string& s) {
  return s.empty() ? 0.0 : std::stod(s);
}
// Mean mask IoU by material, by motion and by distance, one table each.
void write_iou_breakdown(std::ostream& md, const std::vector<ClipReport>& rows) {
  auto distance_bin = [](double d) -> std::string {
    if (d < 10) return "under 10 m";
    if (d < 20) return "10-20 m";
    if (d < 40) return "20-40 m";
    return "40 m and more";
  };
  const std::vector<std::pair<std::string, std::function<std::string(const ClipReport&)>>> by = {
      {"material", [](const ClipReport& r) { return r.material.empty() ? "-" : r.material; }},
      {"motion", [](const ClipReport& r) { return r.motion.empty() ? "-" : r.motion; }},
      {"distance", [&](const ClipReport& r) { return distance_bin(r.distance_m); }}};
  for (const auto& [name, key] : by) {
    std::map<std::string, std::pair<double, int>> groups;
    for (const auto& r : rows)
      if (r.mask_iou >= 0) {
        auto& g = groups[key(r)];
        g.first += r.mask_iou, ++g.second;
      }
    md << "| " << name << " | clips | mean mask IoU |\n|---|---|---|\n";
    for (const auto& [k, g] : groups)
      md << "| " << k << " | " << g.second << " | " << num(g.first / g.second, "%.3f") << " |\n";
    md << "\n";
  }
}

}  // namespace

const std::vector<std::string>& report_columns() {
  static const std::vector<std::string> k = {
      "clip_id",         "status",          "reason",
      "warnings",        "sequences",       "onsets",
      "distance_source", "distance_m",      "manifest_distance_m",
      "anchor_range_m",  "anchor_spread_m", "windows_s",
      "mask_iou",        "camera",          "material",
      "motion"};
  return k;
}

std::vector<std::string> report_cells(const ClipReport& r) {
  return {r.clip_id,
          to_string(r.status),
          r.reason,
          r.warnings,
          std::to_string(r.sequences),
          std::to_string(r.onsets),
          r.distance_source,
          r.distance_source.empty() ? "" : num(r.distance_m),
          r.manifest_distance_m < 0 ? "" : num(r.manifest_distance_m),
          r.distance_source == "lidar" ? num(r.anchor_range_m) : "",
          r.distance_source == "lidar" ? num(r.anchor_spread_m) : "",
          r.windows,
          r.mask_iou < 0 ? "" : num(r.mask_iou, "%.3f"),
          r.camera,
          r.material,
          r.motion};
}

ClipReport report_from_cells(const std::vector<std::string>& header,
                             const std::vector<std::string>& cells) {
  std::map<std::string, std::string> m;
  for (size_t i = 0; i < header.size() && i < cells.size(); ++i) m[header[i]] = cells[i];
  ClipReport r;
  r.clip_id = m["clip_id"];
  r.status = parse_clip_status(m["status"]);
  r.reason = m["reason"];
  r.warnings = m["warnings"];
  r.sequences = m["sequences"].empty() ? 0 : std::stoi(m["sequences"]);
  r.onsets = m["onsets"].empty() ? 0 : std::stoi(m["onsets"]);
  r.distance_source = m["distance_source"];
  r.distance_m = to_d(m["distance_m"]);
  r.manifest_distance_m = m["manifest_distance_m"].empty() ? -1 : to_d(m["manifest_distance_m"]);
  r.anchor_range_m = to_d(m["anchor_range_m"]);
  r.anchor_spread_m = to_d(m["anchor_spread_m"]);
  r.windows = m["windows_s"];
  r.mask_iou = m["mask_iou"].empty() ? -1 : to_d(m["mask_iou"]);
  r.camera = m["camera"];
  r.material = m["material"];
  r.motion = m["motion"];
  return r;
}

const std::vector<std::string>& event_columns() {
  static const std::vector<std::string> k = {
      "clip_id",       "fps",     "event",        "t_video_s",
      "uncertainty_s", "quality", "frame_before", "frame_after",
      "flow_backend",  "track",   "fit"};
  return k;
}

std::vector<std::string> event_cells(const EventRow& e) {
  return {e.clip_id,
          std::to_string(e.fps),
          std::to_string(e.event),
          num(e.t_video_s, "%.7f"),
          num(e.uncertainty_s, "%.7f"),
          e.quality,
          std::to_string(e.frame_before),
          std::to_string(e.frame_after),
          e.flow_backend,
          e.track,
          e.fit};
}

EventRow event_from_cells(const std::vector<std::string>& c) {
  EventRow e;
  e.clip_id = c.at(0);
  e.fps = std::stoi(c.at(1));
  e.event = std::stoi(c.at(2));
  e.t_video_s = std::stod(c.at(3));
  e.uncertainty_s = std::stod(c.at(4));
  e.quality = c.at(5);
  e.frame_before = std::stoi(c.at(6));
  e.frame_after = std::stoi(c.at(7));
  e.flow_backend = c.at(8);
  if (c.size() > 10)
    e.track = c[9], e.fit = c[10];  // part files written before these columns lack them
  return e;
}

void write_report(const std::filesystem::path& folder, const std::vector<ClipReport>& rows,
                  const std::vector<EventRow>& events, const BuildTotals& t) {
  io::CsvWriter csv(report_columns());
  for (const auto& r : rows) csv.add_row(report_cells(r));
  csv.save(folder / "report.csv");
  io::CsvWriter ev(event_columns());
  for (const auto& e : events) ev.add_row(event_cells(e));
  ev.save(folder / "events.csv");

  std::ostringstream md;
  md << "# Dataset build report\n\n"
     << t.clips << " clips, " << t.clips - t.failed << " built, " << t.failed << " failed; "
     << t.sequences << " sequences.\n\n"
     << "| set | train | test |\n|---|---|---|\n"
     << "| audio-visual pairs | " << t.pairs_train << " | " << t.pairs_test << " |\n"
     << "| multi-collision pairs | " << t.multi_train << " | " << t.multi_test << " |\n"
     << "| depth samples | " << t.depth_train << " | " << t.depth_test << " |\n\n"
     << "Video collision times of the depth samples: " << to_string(t.video_time_source)
     << (t.video_time_source == VideoTimeSource::kOracle
             ? " (taken from the simulator's truth, not detected)"
             : "")
     << ".\n\n";
  if (t.default_intrinsics)
    md << "No rig file was given: camera intrinsics were derived from each clip's resolution and a "
       << num(t.hfov_deg, "%.1f") << "° horizontal field of view.\n\n";
  double iou = 0;
  int n_iou = 0;
  for (const auto& r : rows)
    if (r.mask_iou >= 0) iou += r.mask_iou, ++n_iou;
  if (n_iou > 0) {
    md << "Automatic object masks against the truth mask of the body that made each window's "
          "sound: mean IoU "
       << num(iou / n_iou, "%.3f") << " over " << n_iou << " clips.\n\n";
    write_iou_breakdown(md, rows);
  }
  bool any = false;
  for (const auto& r : rows) {
    if (r.status == ClipStatus::kOk && r.reason.empty() && r.warnings.empty()) continue;
    if (!any)
      md << "## Failures and warnings\n\n| clip | status | reason | warnings "
            "|\n|---|---|---|---|\n";
    any = true;
    auto cell = [](std::string text) {
      for (char& ch : text)
        if (ch == '|' || ch == '\n') ch = ' ';
      return text;
    };
    md << "| " << r.clip_id << " | " << to_string(r.status) << " | " << cell(r.reason) << " | "
       << cell(r.warnings) << " |\n";
  }
  md << "\nPer-clip details: report.csv; detected video collisions: events.csv.\n";
  write_text_file_atomic(folder / "report.md", md.str());
}

}  // namespace fbd::dataset
