#pragma once
// An experiment file (experiments/<name>.toml): which methods to compare,
// how to group the test events, and the study's published numbers to show
// beside ours. docs/evaluation.md documents the keys.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fbd/eval/per_event.h"
#include "fbd/vision/scene_anchor.h"

namespace fbd::eval {

// How events are grouped into the rows of a table.
enum class GroupBy { kAll, kFps, kDistance, kMaterial, kMotion, kEnvironment, kObject };
std::string to_string(GroupBy g);
GroupBy parse_group_by(const std::string& name);  // throws fbd::Error (input)

// Metric::kSceneDepth: where a network's map is read at an impact.
using vision::AnchorRegion;

// What is measured per event.
enum class Metric {
  kDepth,      // |est − distance| (m) and its ratio to the distance
  kVideoTime,  // |t_video_est − t_video_true| and |t_video_est − the 240 fps estimate| (ms)
  // MAVNet's pairing precision and recall on the store's test pairs, by pair
  // set (correspondence_eval.h); the groups are correspondence_groups().
  kCorrespondence,
  // A monocular network's whole depth map on the LiDAR pixels: as it is,
  // anchored on the `anchor` method's depths of the scene's impacts, and
  // aligned to the LiDAR map itself (the oracle). Methods are monocular ones.
  kSceneDepth,
};
std::string to_string(Metric m);
Metric parse_metric(const std::string& name);

// The groups of Metric::kCorrespondence, in table order: the pair sets
// (single collisions, multiple similar, multiple different), then "all".
const std::vector<std::string>& correspondence_groups();
// The one method Metric::kCorrespondence scores: the only one with MAVNet.
inline constexpr const char* kCorrespondenceMethod = "fbdepth";

// A number the study published for one (method, group) cell.
struct StudyValue {
  std::string method;  // a method name of this experiment
  std::string group;   // a group label (see group_label)
  std::optional<double> median_m, p25_m, p75_m, mean_m, median_rel, mean_rel;
  std::optional<double> median_ms;  // video timing
  std::optional<double> precision, recall;
  std::string note;  // e.g. "Fig. 12"
};

struct Experiment {
  std::string name;   // file stem unless given
  std::string title;  // the table's heading
  std::filesystem::path path;
  std::vector<std::string> methods;  // rows of the table, in order
  GroupBy group_by = GroupBy::kFps;
  Metric metric = Metric::kDepth;
  std::vector<int> fps;  // frame rates under test; empty: every rate the store holds
  // Upper edges of the distance bands (m), for GroupBy::kDistance: [10, 30]
  // gives "< 10 m", "10–30 m", "≥ 30 m".
  std::vector<double> distance_bands_m{10, 30};
  // Metric::kSceneDepth: the method whose depths anchor the maps (at the
  // experiment's one rate, or the store's highest).
  std::string anchor = "physics";
  // Where the network is read at an impact: the object's mask, or the band of
  // surface just below it (what a falling object lands on).
  AnchorRegion anchor_region = AnchorRegion::kObject;
  std::vector<StudyValue> study;
};

// `known_methods` are the names the evaluation can run; an unknown key, an
// unknown method, group or metric, or a study value naming a method or
// group the experiment lacks is an fbd::Error (input) naming the file and
// the key. With metric "correspondence" the grouping is the pair set
// (group_by is "all", its default there), methods must be ["fbdepth"] (the
// network scored is MAVNet itself), `fps` is refused and study values give
// only precision and recall.
Experiment read_experiment(const std::filesystem::path& path,
                           const std::vector<std::string>& known_methods);

// The group an event belongs to under the experiment's grouping ("240",
// "< 10 m", "wood", "all").
std::string group_label(const Experiment& e, const EventRow& row);
// Every group label the experiment can produce, in table order, for the
// groups that have no natural order (materials, motions) in the order met.
std::vector<std::string> group_order(const Experiment& e, const std::vector<EventRow>& rows);

}  // namespace fbd::eval
