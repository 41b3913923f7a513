#pragma once
// Metric depth of the whole scene from one recording: a monocular network's
// map anchored on the depths FBDepth (or any method) measured at the scene's
// impacts (vision/scene_anchor.h), scored on the LiDAR pixels beside the
// network as it is and beside the network aligned to the LiDAR map itself,
// the oracle no recording without a scanner has.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fbd/eval/experiment.h"
#include "fbd/eval/monocular_eval.h"
#include "fbd/eval/per_event.h"
#include "fbd/io/rig.h"
#include "fbd/vision/scene_anchor.h"

namespace fbd::eval {

// One sequence's collision frame as a network saw it.
struct SceneFrame {
  std::string sequence, clip_id;
  std::string scene;  // recordings of one static scene share it; empty: the recording's own
  double distance_m = 0;
  MonocularFrame frame;
  cv::Mat network;  // the network's map in its own space
  vision::MonocularOutput output = vision::MonocularOutput::kMetricDepth;
  io::CameraIntrinsics camera;
};

struct SceneDepthResult {
  std::vector<MapRow> rows;           // per frame: the variants below, named after `method`
  int frames = 0;                     // frames with a LiDAR map
  int anchored = 0;                   // … of them with an anchored map
  std::vector<std::string> failures;  // per clip without a fit: why
  // An example for the picture: the frame, its anchored map and the LiDAR map.
  cv::Mat example_rgb, example_anchored_m, example_lidar_m;
};

// The frames of one network, and the anchor method's depth (a range from the
// camera) per sequence where it has one. The impacts of one recording share
// its static scene and camera, and so do those of recordings that name one
// scene: each scene's anchors are fitted together (robustly, when there are
// several) and the fit scales every one of its frames. Variants: "<method>" (metric networks only,
// as they are),
// "<method> anchored (<anchor>)", "<method> LiDAR-aligned (oracle)".
SceneDepthResult evaluate_scene_depth(const std::string& method, const std::string& anchor,
                                      const std::vector<SceneFrame>& frames,
                                      const std::map<std::string, double>& anchor_range_m,
                                      AnchorRegion region = AnchorRegion::kObject);

// A scene_depth experiment's files in `dir`: maps.csv, table.md (`header`
// first, `footer` last) and scene-<network>.png, from the frames of each of
// its networks and the anchor method's rows at `anchor_fps`.
void write_scene_depth_experiment(const Experiment& e, const std::vector<EventRow>& rows,
                                  int anchor_fps,
                                  const std::map<std::string, std::vector<SceneFrame>>& frames,
                                  const std::filesystem::path& dir, const std::string& header,
                                  const std::string& footer);

// frame | anchored map | LiDAR map side by side, the maps in one colour scale
// (near warm, far cool; no LiDAR depth black), as a PNG.
void write_scene_picture(const std::filesystem::path& path, const SceneDepthResult& result);

}  // namespace fbd::eval
