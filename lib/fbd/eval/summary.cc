#include "fbd/eval/summary.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>

#include "fbd/core/stats.h"
#include "fbd/core/strprintf.h"
#include "fbd/eval/table_cells.h"
#include "fbd/io/csv.h"

namespace fbd::eval {
namespace {

// CSV cells: the shortest exact text; empty when there is nothing to report.
std::string cell(double v, int n) {
  if (n == 0) return "";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

const StudyValue* study_for(const Experiment& e, const std::string& method,
                            const std::string& group) {
  for (const auto& s : e.study)
    if (s.method == method && s.group == group) return &s;
  return nullptr;
}

std::string metres(const std::optional<double>& v) {
  return v ? strprintf("%.2f", *v) : kDash;
}
std::string millis(const std::optional<double>& v) {
  return v ? strprintf("%.1f", *v) : kDash;
}

std::optional<double> median_of(const Spread& s) {
  return s.n > 0 ? std::optional<double>(s.median) : std::nullopt;
}

std::string range(const Spread& s, const char* f) {
  if (s.n == 0) return kDash;
  return strprintf(f, s.p25) + "\u2013" + strprintf(f, s.p75);
}

// A study that published only a mean still gets its number shown, marked.
std::string study_metres(const StudyValue* s) {
  if (!s) return kDash;
  if (s->median_m) return metres(s->median_m);
  if (s->mean_m) return "mean " + metres(s->mean_m);
  return kDash;
}
std::string study_rel(const StudyValue* s) {
  if (!s) return kDash;
  if (s->median_rel) return percent(s->median_rel);
  if (s->mean_rel) return "mean " + percent(s->mean_rel);
  return kDash;
}

std::string table_row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}

}  // namespace

Spread spread_of(std::vector<double> values) {
  Spread s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  // fbd::percentile interpolates as numpy.percentile's default ("linear").
  s.median = percentile(values, 50);
  s.p25 = percentile(values, 25);
  s.p75 = percentile(values, 75);
  s.mean = mean(values);
  return s;
}

std::vector<SummaryRow> summarize(const Experiment& e, const std::vector<EventRow>& rows) {
  auto tested = [&](const EventRow& r) {
    return std::count(e.methods.begin(), e.methods.end(), r.method) &&
           (e.fps.empty() || std::count(e.fps.begin(), e.fps.end(), r.fps));
  };
  std::vector<EventRow> kept;
  for (const auto& r : rows)
    if (tested(r)) kept.push_back(r);

  // The 240 fps estimate of each event is the reference even when the
  // experiment does not list 240 among its rates; the first row wins.
  using Key = std::tuple<std::string, std::string, std::string>;
  std::map<Key, double> at_240;
  for (const auto& r : rows)
    if (r.fps == 240 && r.t_video_est_s)
      at_240.emplace(Key{r.clip_id, r.sequence, r.method}, *r.t_video_est_s);

  std::vector<SummaryRow> out;
  for (const auto& group : group_order(e, kept)) {
    for (const auto& method : e.methods) {
      SummaryRow s;
      s.method = method;
      s.group = group;
      std::vector<double> err_m, rel, video_ms, vs240_ms;
      for (const auto& r : kept) {
        if (r.method != method || group_label(e, r) != group) continue;
        ++s.events;
        const bool estimated =
            e.metric == Metric::kDepth ? r.est_m.has_value() : r.t_video_est_s.has_value();
        if (!estimated) ++s.failed;
        if (const auto v = r.abs_err_m()) err_m.push_back(*v);
        if (const auto v = r.abs_rel()) rel.push_back(*v);
        if (const auto v = r.video_err_s()) video_ms.push_back(std::abs(*v) * 1000);
        if (r.fps != 240 && r.t_video_est_s) {
          const auto ref = at_240.find(Key{r.clip_id, r.sequence, r.method});
          if (ref != at_240.end())
            vs240_ms.push_back(std::abs(*r.t_video_est_s - ref->second) * 1000);
        }
      }
      s.abs_err_m = spread_of(err_m);
      s.abs_rel = spread_of(rel);
      s.video_err_ms = spread_of(video_ms);
      s.video_vs_240_ms = spread_of(vs240_ms);
      out.push_back(std::move(s));
    }
  }
  return out;
}

void write_summary_csv(const std::filesystem::path& path, const Experiment& e,
                       const std::vector<SummaryRow>& summary) {
  // `metric` (not in the original column list) tells a plotting script which
  // errors the file is about without the experiment file.
  io::CsvWriter w({"experiment",
                   "metric",
                   "method",
                   "group",
                   "events",
                   "failed",
                   "n",
                   "median_m",
                   "p25_m",
                   "p75_m",
                   "mean_m",
                   "median_rel",
                   "p25_rel",
                   "p75_rel",
                   "mean_rel",
                   "video_n",
                   "video_median_ms",
                   "video_p25_ms",
                   "video_p75_ms",
                   "vs240_n",
                   "vs240_median_ms"});
  for (const auto& s : summary) {
    const auto& m = s.abs_err_m;
    const auto& r = s.abs_rel;
    const auto& v = s.video_err_ms;
    const auto& c = s.video_vs_240_ms;
    w.add_row({e.name,
               to_string(e.metric),
               s.method,
               s.group,
               std::to_string(s.events),
               std::to_string(s.failed),
               std::to_string(m.n),
               cell(m.median, m.n),
               cell(m.p25, m.n),
               cell(m.p75, m.n),
               cell(m.mean, m.n),
               cell(r.median, r.n),
               cell(r.p25, r.n),
               cell(r.p75, r.n),
               cell(r.mean, r.n),
               std::to_string(v.n),
               cell(v.median, v.n),
               cell(v.p25, v.n),
               cell(v.p75, v.n),
               std::to_string(c.n),
               cell(c.median, c.n)});
  }
  w.save(path);
}

std::string table_heading_markdown(const Experiment& e, bool simulated,
                                   const std::string& provenance) {
  std::string out = "## " + e.title + "\n\n";
  std::string line = simulated ? "Simulated data (fbd-simulate)" : "";
  if (!provenance.empty()) line += (line.empty() ? "" : "; ") + provenance;
  if (!line.empty()) out += line + (line.back() == '.' ? "\n\n" : ".\n\n");
  return out;
}

std::string summary_table_markdown(const Experiment& e, const std::vector<SummaryRow>& summary,
                                   bool simulated, const std::string& provenance) {
  std::string out = table_heading_markdown(e, simulated, provenance);

  auto counts = [](const SummaryRow& s) {
    return std::to_string(s.events - s.failed) + " (" + std::to_string(s.failed) + ")";
  };
  if (e.metric == Metric::kDepth) {
    out += table_row({"group", "method", "n (failed)", "median m", "p25\u2013p75 m", "mean m",
                      "median AbsRel", "study median m", "study AbsRel"});
    out += "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& s : summary) {
      const StudyValue* st = study_for(e, s.method, s.group);
      const auto& m = s.abs_err_m;
      out += table_row({s.group, s.method, counts(s), metres(median_of(m)), range(m, "%.2f"),
                        m.n ? metres(m.mean) : kDash, percent(median_of(s.abs_rel)),
                        study_metres(st), study_rel(st)});
    }
    return out;
  }

  // Video timing: the study's improvement ratio is the frame period over the
  // timing error against the 240 fps estimate: how much finer than a frame
  // the contact is timed.
  out += table_row({"group", "method", "n (failed)", "median ms vs truth", "p25\u2013p75 ms",
                    "median ms vs 240 fps", "improvement ratio", "study median ms"});
  out += "|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& s : summary) {
    const StudyValue* st = study_for(e, s.method, s.group);
    const auto& c = s.video_vs_240_ms;
    std::string ratio = kDash;
    const int fps = e.group_by == GroupBy::kFps ? std::atoi(s.group.c_str()) : 0;
    if (fps > 0 && c.n > 0 && c.median > 0)
      ratio = strprintf("%.1f", 1000.0 / fps / c.median) + "\u00d7";
    out += table_row({s.group, s.method, counts(s), millis(median_of(s.video_err_ms)),
                      range(s.video_err_ms, "%.1f"), millis(median_of(c)), ratio,
                      st ? millis(st->median_ms) : kDash});
  }
  return out;
}

}  // namespace fbd::eval
