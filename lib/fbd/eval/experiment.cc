#include "fbd/eval/experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <toml.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"
#include "fbd/core/utf8.h"

namespace fbd::eval {
namespace {

constexpr EnumNames<GroupBy, 7> kGroupByNames{{{GroupBy::kAll, "all"},
                                               {GroupBy::kFps, "fps"},
                                               {GroupBy::kDistance, "distance"},
                                               {GroupBy::kMaterial, "material"},
                                               {GroupBy::kMotion, "motion"},
                                               {GroupBy::kEnvironment, "environment"},
                                               {GroupBy::kObject, "object"}}};

constexpr EnumNames<Metric, 4> kMetricNames{{{Metric::kDepth, "depth"},
                                             {Metric::kVideoTime, "video_time"},
                                             {Metric::kCorrespondence, "correspondence"},
                                             {Metric::kSceneDepth, "scene_depth"}}};

const std::set<std::string> kTopKeys{"name",   "title",        "methods",          "group_by",
                                     "metric", "fps",          "distance_bands_m", "study",
                                     "anchor", "anchor_region"};

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Typed reads of one key, with errors that name the file and the key rather
// than toml11's cast names.
class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}
  [[noreturn]] void fail(const std::string& reason) const { throw_input_error(where_, reason); }

  // Rejects keys outside `known`; sorted so the message does not depend on hashing.
  void check_keys(const toml::value& table, const std::set<std::string>& known,
                  const std::string& context) const {
    std::vector<std::string> unknown;
    for (const auto& [key, value] : table.as_table())
      if (!known.count(key)) unknown.push_back(key);
    std::sort(unknown.begin(), unknown.end());
    if (!unknown.empty()) fail("unknown key '" + unknown.front() + "'" + context);
  }

  std::string string(const toml::value& v, const std::string& key) const {
    if (!v.is_string()) fail(key + " must be a string");
    return v.as_string().str;
  }
  double number(const toml::value& v, const std::string& key) const {
    if (v.is_integer()) return static_cast<double>(v.as_integer());
    if (v.is_floating() && std::isfinite(v.as_floating())) return v.as_floating();
    fail(key + " must be a finite number");
  }
  const toml::array& array(const toml::value& v, const std::string& key) const {
    if (!v.is_array()) fail(key + " must be an array");
    return v.as_array();
  }

 private:
  std::string where_;
};

bool is_fps_label(const std::string& s) {
  return !s.empty() && s.size() < 8 && s[0] != '0' &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Labels of the distance bands, nearest first.
std::vector<std::string> band_labels(const std::vector<double>& edges) {
  if (edges.empty()) return {"all"};
  std::vector<std::string> labels{"< " + format_g(edges.front()) + " m"};
  for (size_t i = 1; i < edges.size(); ++i)
    labels.push_back(format_g(edges[i - 1]) + "\u2013" + format_g(edges[i]) + " m");
  labels.push_back("\u2265 " + format_g(edges.back()) + " m");
  return labels;
}

size_t band_of(const std::vector<double>& edges, double distance_m) {
  // Upper edges are exclusive: 10.0 belongs to "10–30 m".
  return static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), distance_m) -
                             edges.begin());
}

// Why `group` is not a label the experiment's grouping can produce, or "".
std::string group_problem(const Experiment& e, const std::string& group) {
  if (e.metric == Metric::kCorrespondence) {
    const auto& sets = correspondence_groups();
    if (std::find(sets.begin(), sets.end(), group) != sets.end()) return "";
    return "the correspondence groups are " + join(sets);
  }
  switch (e.group_by) {
    case GroupBy::kAll:
      return group == "all" ? "" : "group_by = \"all\" has only the group \"all\"";
    case GroupBy::kFps: {
      if (!is_fps_label(group)) return "an fps group is a whole frame rate such as \"240\"";
      if (e.fps.empty()) return "";
      std::vector<std::string> rates;
      for (int f : e.fps) rates.push_back(std::to_string(f));
      if (std::find(rates.begin(), rates.end(), group) != rates.end()) return "";
      return "the experiment's rates are " + join(rates);
    }
    case GroupBy::kDistance: {
      const auto labels = band_labels(e.distance_bands_m);
      if (std::find(labels.begin(), labels.end(), group) != labels.end()) return "";
      return "the distance bands are " + join(labels);
    }
    default:
      return group.empty() ? "a group must not be empty" : "";
  }
}

// One table of the [[study]] keys serves both the unknown-key check and the reads.
const std::map<std::string, std::string StudyValue::*> kStudyText{
    {"method", &StudyValue::method}, {"group", &StudyValue::group}, {"note", &StudyValue::note}};
const std::map<std::string, std::optional<double> StudyValue::*> kStudyNumbers{
    {"median_m", &StudyValue::median_m},     {"p25_m", &StudyValue::p25_m},
    {"p75_m", &StudyValue::p75_m},           {"mean_m", &StudyValue::mean_m},
    {"median_rel", &StudyValue::median_rel}, {"mean_rel", &StudyValue::mean_rel},
    {"median_ms", &StudyValue::median_ms},   {"precision", &StudyValue::precision},
    {"recall", &StudyValue::recall}};

StudyValue read_study(const Reader& in, const toml::value& t, const std::string& context) {
  std::set<std::string> known;
  for (const auto& [key, member] : kStudyText) known.insert(key);
  for (const auto& [key, member] : kStudyNumbers) known.insert(key);
  in.check_keys(t, known, " in " + context);
  StudyValue s;
  for (const auto& [key, v] : t.as_table()) {
    const std::string name = context + "." + key;
    if (const auto text = kStudyText.find(key); text != kStudyText.end())
      s.*(text->second) = in.string(v, name);
    else
      s.*(kStudyNumbers.at(key)) = in.number(v, name);
  }
  if (!t.contains("method")) in.fail(context + " has no method");
  if (!t.contains("group")) in.fail(context + " has no group");
  return s;
}

}  // namespace

std::string to_string(GroupBy g) {
  return enum_name(kGroupByNames, g);
}
GroupBy parse_group_by(const std::string& name) {
  return parse_enum(kGroupByNames, name, "grouping", "group_by");
}
const std::vector<std::string>& correspondence_groups() {
  static const std::vector<std::string> groups{"single", "multi_similar", "multi_different", "all"};
  return groups;
}

std::string to_string(Metric m) {
  return enum_name(kMetricNames, m);
}
Metric parse_metric(const std::string& name) {
  return parse_enum(kMetricNames, name, "metric", "metric");
}

Experiment read_experiment(const std::filesystem::path& path,
                           const std::vector<std::string>& known_methods) {
  const std::string where = path.string();
  if (!std::filesystem::exists(path)) throw_input_error(where, "no such file");
  const std::string text = read_text_file(path);
  require_utf8(text, where, "TOML");  // before toml11, which misreads bad bytes
  toml::value data;
  try {
    std::istringstream in(text);
    data = toml::parse(in, where);
  } catch (const std::exception& ex) {
    throw_input_error(where, std::string("malformed experiment file: ") + ex.what());
  }
  const Reader in(where);
  in.check_keys(data, kTopKeys, "");

  Experiment e;
  e.path = path;
  e.name = data.contains("name") ? in.string(data.at("name"), "name") : path.stem().string();
  e.title = data.contains("title") ? in.string(data.at("title"), "title") : e.name;

  if (!data.contains("methods")) in.fail("no methods");
  for (const auto& v : in.array(data.at("methods"), "methods")) {
    const std::string m = in.string(v, "methods");
    if (std::find(known_methods.begin(), known_methods.end(), m) == known_methods.end())
      in.fail("methods: unknown method '" + m + "' (valid: " + join(known_methods) + ")");
    if (std::find(e.methods.begin(), e.methods.end(), m) != e.methods.end())
      in.fail("methods: '" + m + "' is listed twice");
    e.methods.push_back(m);
  }
  if (e.methods.empty()) in.fail("methods is empty");

  // parse_* name the value as the subject; here the file is the subject.
  if (data.contains("metric")) {
    const std::string m = in.string(data.at("metric"), "metric");
    try {
      e.metric = parse_metric(m);
    } catch (const Error& err) {
      in.fail("metric '" + m + "': " + err.reason());
    }
  }
  const bool correspondence = e.metric == Metric::kCorrespondence;
  if (correspondence) e.group_by = GroupBy::kAll;  // its groups are the pair sets
  if (data.contains("group_by")) {
    const std::string g = in.string(data.at("group_by"), "group_by");
    try {
      e.group_by = parse_group_by(g);
    } catch (const Error& err) {
      in.fail("group_by '" + g + "': " + err.reason());
    }
    if (correspondence && e.group_by != GroupBy::kAll)
      in.fail("group_by '" + g + "': metric \"correspondence\" groups the pairs by set (" +
              join(correspondence_groups()) + "); group_by must be \"all\" or left out");
  }
  // The correspondence metric scores the network itself on the store's test
  // pairs, not a method's depths: only the method that runs MAVNet has one.
  if (correspondence && e.methods != std::vector<std::string>{kCorrespondenceMethod})
    in.fail("methods: metric \"correspondence\" scores MAVNet itself; methods must be [\"" +
            std::string(kCorrespondenceMethod) + "\"], not [" + join(e.methods) + "]");
  if (correspondence && data.contains("fps"))
    in.fail("fps: metric \"correspondence\" scores pairs, which have no frame rate");
  if (data.contains("fps")) {
    for (const auto& v : in.array(data.at("fps"), "fps")) {
      if (!v.is_integer() || v.as_integer() <= 0 || v.as_integer() > 100000)
        in.fail("fps must be an array of positive whole frame rates");
      const int f = static_cast<int>(v.as_integer());
      if (std::find(e.fps.begin(), e.fps.end(), f) != e.fps.end())
        in.fail("fps: " + std::to_string(f) + " is listed twice");
      e.fps.push_back(f);
    }
  }
  if (data.contains("anchor")) {
    e.anchor = in.string(data.at("anchor"), "anchor");
    if (e.metric != Metric::kSceneDepth) in.fail("anchor: only metric \"scene_depth\" has one");
    if (std::find(known_methods.begin(), known_methods.end(), e.anchor) == known_methods.end())
      in.fail("anchor: unknown method '" + e.anchor + "' (valid: " + join(known_methods) + ")");
  }
  if (data.contains("anchor_region")) {
    const std::string r = in.string(data.at("anchor_region"), "anchor_region");
    if (e.metric != Metric::kSceneDepth)
      in.fail("anchor_region: only metric \"scene_depth\" has one");
    try {
      e.anchor_region = vision::parse_anchor_region(r);
    } catch (const Error& err) {
      in.fail("anchor_region '" + r + "': " + err.reason());
    }
  }
  if (e.metric == Metric::kSceneDepth && e.fps.size() > 1)
    in.fail("fps: metric \"scene_depth\" anchors at one rate; give at most one");
  if (data.contains("distance_bands_m")) {
    e.distance_bands_m.clear();
    for (const auto& v : in.array(data.at("distance_bands_m"), "distance_bands_m")) {
      const double d = in.number(v, "distance_bands_m");
      if (!(d > 0) || (!e.distance_bands_m.empty() && !(d > e.distance_bands_m.back())))
        in.fail("distance_bands_m must be increasing positive numbers");
      e.distance_bands_m.push_back(d);
    }
    if (e.distance_bands_m.empty()) in.fail("distance_bands_m is empty");
  }

  if (data.contains("study")) {
    const auto& studies = in.array(data.at("study"), "study");
    for (size_t i = 0; i < studies.size(); ++i) {
      const std::string context = "[[study]] #" + std::to_string(i + 1);
      if (!studies[i].is_table()) in.fail("study must be an array of tables ([[study]])");
      StudyValue s = read_study(in, studies[i], context);
      for (const auto& [key, member] : kStudyNumbers) {
        const std::optional<double>& v = s.*member;
        const bool ratio = key == "precision" || key == "recall";
        if (v && ratio && !(*v >= 0 && *v <= 1))
          in.fail(context + "." + key + " must be a ratio in [0, 1] (0.945 for 94.5 %)");
        if (v && correspondence && !ratio)
          in.fail(context + "." + key +
                  ": metric \"correspondence\" shows only the study's precision and recall");
      }
      if (std::find(e.methods.begin(), e.methods.end(), s.method) == e.methods.end())
        in.fail(context + ": method '" + s.method + "' is not among methods (" + join(e.methods) +
                ")");
      const std::string problem = group_problem(e, s.group);
      if (!problem.empty())
        in.fail(context + ": group '" + s.group + "' cannot occur under group_by = \"" +
                to_string(e.group_by) + "\": " + problem);
      e.study.push_back(std::move(s));
    }
  }
  return e;
}

std::string group_label(const Experiment& e, const EventRow& row) {
  // Rows without the attribute form their own group rather than vanish.
  auto named = [](const std::string& s) { return s.empty() ? std::string("unknown") : s; };
  switch (e.group_by) {
    case GroupBy::kAll:
      return "all";
    case GroupBy::kFps:
      return std::to_string(row.fps);
    case GroupBy::kDistance:
      if (e.distance_bands_m.empty()) return "all";
      return band_labels(e.distance_bands_m)[band_of(e.distance_bands_m, row.distance_m)];
    case GroupBy::kMaterial:
      return named(row.material);
    case GroupBy::kMotion:
      return named(row.motion);
    case GroupBy::kEnvironment:
      return named(row.environment);
    case GroupBy::kObject:
      return named(row.object);
  }
  return "all";
}

std::vector<std::string> group_order(const Experiment& e, const std::vector<EventRow>& rows) {
  std::vector<std::string> order;
  if (rows.empty()) return order;
  if (e.group_by == GroupBy::kFps) {
    std::set<int> rates;
    for (const auto& r : rows)
      if (e.fps.empty() || std::count(e.fps.begin(), e.fps.end(), r.fps)) rates.insert(r.fps);
    // Every rate the experiment tests gets a row, so a rate that produced no
    // events shows as a gap rather than disappearing from the table.
    if (!rates.empty()) rates.insert(e.fps.begin(), e.fps.end());
    for (auto it = rates.rbegin(); it != rates.rend(); ++it) order.push_back(std::to_string(*it));
    return order;
  }
  if (e.group_by == GroupBy::kDistance && !e.distance_bands_m.empty()) {
    const auto labels = band_labels(e.distance_bands_m);
    std::vector<bool> seen(labels.size(), false);
    for (const auto& r : rows) seen[band_of(e.distance_bands_m, r.distance_m)] = true;
    for (size_t i = 0; i < labels.size(); ++i)
      if (seen[i]) order.push_back(labels[i]);
    return order;
  }
  for (const auto& r : rows) {
    const std::string g = group_label(e, r);
    if (std::find(order.begin(), order.end(), g) == order.end()) order.push_back(g);
  }
  return order;
}

}  // namespace fbd::eval
