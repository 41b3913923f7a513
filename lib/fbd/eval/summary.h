#pragma once
// An experiment's numbers: per (method, group), how many events were
// measured and failed and the spread of the errors; then summary.csv and
// table.md with the study's published value in the same row.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fbd/eval/experiment.h"
#include "fbd/eval/per_event.h"

namespace fbd::eval {

struct Spread {
  int n = 0;
  double median = 0, p25 = 0, p75 = 0, mean = 0;  // undefined when n == 0
};
// Median and quartiles by linear interpolation between order statistics
// (numpy's default), so a reader's numpy gives the same numbers.
Spread spread_of(std::vector<double> values);

struct SummaryRow {
  std::string method, group;
  int events = 0;             // rows of this method and group
  int failed = 0;             // rows without an estimate
  Spread abs_err_m, abs_rel;  // metric depth
  Spread video_err_ms;        // metric video_time: |est − truth|
  Spread video_vs_240_ms;     // metric video_time: |est − the same event's 240 fps estimate|
};

// Rows of methods the experiment does not name, and rows at rates it does
// not test, are left out.
std::vector<SummaryRow> summarize(const Experiment& e, const std::vector<EventRow>& rows);

void write_summary_csv(const std::filesystem::path& path, const Experiment& e,
                       const std::vector<SummaryRow>& summary);
// The head of every experiment's table.md: "## <title>", then one line
// saying the data are simulated when `simulated` and naming `provenance`.
std::string table_heading_markdown(const Experiment& e, bool simulated,
                                   const std::string& provenance);
// The Markdown table: one row per (group, method), ours beside the study's
// value where it published one, and a line saying the data are simulated
// when `simulated` (every table made from fbd-simulate's data says so).
std::string summary_table_markdown(const Experiment& e, const std::vector<SummaryRow>& summary,
                                   bool simulated, const std::string& provenance);

}  // namespace fbd::eval
