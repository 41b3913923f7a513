#pragma once
// Metric depth of a recording's whole scene: a monocular network's map of one
// frame, scaled (and for inverse depth shifted) so that its depth at each
// impact's object equals the depth measured from the sound's delay
// (vision/scene_anchor.h). fbd-measure writes it; no LiDAR is needed.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"
#include "fbd/vision/scene_anchor.h"

namespace fbd::infer {

class MonocularDepth;  // monocular_depth.h

// One measured impact: where and when its object touched, and how far.
struct SceneImpact {
  int index = 0;         // the impact (MeasuredEvent::index)
  double t_video_s = 0;  // the video contact time
  cv::Rect box_px;       // the object around the contact, source pixels
  double range_m = 0;    // the measured depth: a range from the camera centre
};

struct SceneDepthOptions {
  vision::AnchorRegion region = vision::AnchorRegion::kObject;
  // The width the frames are fed to the network at (height by the source's
  // aspect ratio); 0: the source's own. A network trained by fbd-train
  // monodepth knows the scale of the frames it learnt on (the builder's
  // --full-width).
  int frame_width_px = 0;
};

struct SceneDepth {
  std::string reason;  // why there is no map; empty when there is one
  bool ok() const { return reason.empty(); }
  double t_frame_s = 0;        // the frame the map is of: the first anchored impact's contact
  int frame_index = -1;        // … which impact that was
  cv::Mat rgb;                 // that frame as the network saw it (CV_8UC3, RGB)
  cv::Mat depth_m;             // metric depth (camera z) at rgb's size, CV_32FC1, 0 = none
  vision::SceneAnchorFit fit;  // over the impacts, in their order
  std::vector<int> impacts;    // the impacts of `fit`'s anchors, same order
};

// Decodes each impact's contact frame, runs `net` on it, reads the network at
// the impact's object (`options.region`), converts the range to the map's
// depth along the optical axis with `camera`, and fits the anchors robustly.
// An impact whose box is empty or whose read value is not finite is left out;
// with none left, or no fit, the result has a reason and no map.
SceneDepth anchor_scene_depth(const MonocularDepth& net, io::MediaReader& reader,
                              const io::CameraIntrinsics& camera,
                              const std::vector<SceneImpact>& impacts,
                              const SceneDepthOptions& options = {});

// A depth map (CV_32FC1, m, 0 = none) as a file, under a temporary name and
// renamed: .png as 16 bits of depth × 256 (the KITTI convention: 0 = none,
// 1/256 m steps up to 256 m), .tif/.tiff as 32-bit float metres. Throws
// fbd::Error (input) naming the file for another extension or a failed write.
void write_depth_map(const std::filesystem::path& path, const cv::Mat& depth_m);
// The same check of the extension, for before any work starts.
void check_depth_map_path(const std::filesystem::path& path);

}  // namespace fbd::infer
