#include "fbd/eval/per_event.h"

#include <charconv>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/io/csv.h"

namespace fbd::eval {
namespace {

// The shortest text that reads back as the same double, so a reader who
// recomputes a table from the CSV gets our numbers to the last bit.
std::string format_number(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, *v);
  return std::string(buf, res.ptr);
}

std::string format_flag(bool b) {
  return b ? "1" : "0";
}

bool parse_flag(const io::CsvTable& t, size_t row, const std::string& column) {
  const std::string& s = t.cell(row, column);
  if (s == "0") return false;
  if (s == "1") return true;
  t.fail(row, column, "'" + s + "' is not 0 or 1");
}

int parse_fps(const io::CsvTable& t, size_t row) {
  const auto v = t.number(row, "fps");
  if (!v) t.fail(row, "fps", "empty frame rate");
  if (*v != std::floor(*v) || *v <= 0 || *v > 1e6)
    t.fail(row, "fps", "'" + t.cell(row, "fps") + "' is not a positive whole frame rate");
  return static_cast<int>(*v);
}

}  // namespace

std::optional<double> EventRow::abs_err_m() const {
  if (!est_m || !std::isfinite(distance_m)) return std::nullopt;
  return std::abs(*est_m - distance_m);
}

// A zero distance has no relative error (there is no true distance to divide by).
std::optional<double> EventRow::abs_rel() const {
  const auto err = abs_err_m();
  if (!err || !(distance_m > 0)) return std::nullopt;
  return *err / distance_m;
}

std::optional<double> EventRow::video_err_s() const {
  if (!t_video_est_s || !t_video_true_s) return std::nullopt;
  return *t_video_est_s - *t_video_true_s;
}

const std::vector<std::string>& event_columns() {
  static const std::vector<std::string> columns{
      "clip_id",       "sequence",       "fps",           "object",
      "material",      "motion",         "environment",   "distance_m",
      "t_video_est_s", "t_video_true_s", "t_audio_est_s", "est_m",
      "abs_err_m",     "abs_rel",        "method",        "no_onset",
      "no_mask",       "no_video_event", "reason"};
  return columns;
}

void write_event_rows(const std::filesystem::path& path, const std::vector<EventRow>& rows) {
  io::CsvWriter w(event_columns());
  for (const auto& r : rows)
    w.add_row({r.clip_id, r.sequence, std::to_string(r.fps), r.object, r.material, r.motion,
               r.environment, format_number(r.distance_m), format_number(r.t_video_est_s),
               format_number(r.t_video_true_s), format_number(r.t_audio_est_s),
               format_number(r.est_m), format_number(r.abs_err_m()), format_number(r.abs_rel()),
               r.method, format_flag(r.no_onset), format_flag(r.no_mask),
               format_flag(r.no_video_event), r.reason});
  w.save(path);
}

std::vector<EventRow> read_event_rows(const std::filesystem::path& path) {
  const std::string where = path.string();
  if (!std::filesystem::exists(path)) throw_input_error(where, "no such file");
  const auto t = io::CsvTable::read(path);
  // abs_err_m and abs_rel are derived; a file without them still reads.
  for (const auto& c : event_columns())
    if (c != "abs_err_m" && c != "abs_rel" && !t.has_column(c))
      throw_input_error(where, "no column '" + c + "'");
  std::vector<EventRow> rows;
  rows.reserve(t.rows());
  for (size_t i = 0; i < t.rows(); ++i) {
    EventRow r;
    r.clip_id = t.cell(i, "clip_id");
    r.sequence = t.cell(i, "sequence");
    r.fps = parse_fps(t, i);
    r.object = t.cell(i, "object");
    r.material = t.cell(i, "material");
    r.motion = t.cell(i, "motion");
    r.environment = t.cell(i, "environment");
    const auto d = t.number(i, "distance_m");
    if (!d) t.fail(i, "distance_m", "empty distance");
    r.distance_m = *d;
    r.t_video_est_s = t.number(i, "t_video_est_s");
    r.t_video_true_s = t.number(i, "t_video_true_s");
    r.t_audio_est_s = t.number(i, "t_audio_est_s");
    r.est_m = t.number(i, "est_m");
    r.method = t.cell(i, "method");
    if (r.method.empty()) t.fail(i, "method", "empty method");
    r.no_onset = parse_flag(t, i, "no_onset");
    r.no_mask = parse_flag(t, i, "no_mask");
    r.no_video_event = parse_flag(t, i, "no_video_event");
    r.reason = t.cell(i, "reason");
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace fbd::eval
