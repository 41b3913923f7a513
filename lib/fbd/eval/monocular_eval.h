#pragma once
// The monocular baselines on a store's test sequences: the network's depth at
// the colliding object (the object's mask at the collision frame, placed in
// the whole frame) as a range from the camera centre, which is what FBDepth
// and the truth measure, and the depth-map metrics on the LiDAR pixels.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fbd/infer/monocular_depth.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/rig.h"
#include "fbd/vision/depth_map_metrics.h"

namespace fbd::eval {

// What a sequence of the store gives a monocular network.
struct MonocularFrame {
  cv::Mat rgb;          // frame_full, CV_8UC3 RGB
  cv::Mat depth_map_m;  // the LiDAR depth (camera z), CV_32FC1, 0 = none; empty without a scan
  cv::Mat object_mask;  // CV_8UC1 of rgb's size: the object at that frame
  int source_width = 0, source_height = 0;  // the recording's frame, which rgb downscales
};

// Reads sequence `id`'s frame_full, depth_map and the object's mask at that
// frame (mask_crop placed by crop_box). Returns nothing, with the reason,
// when the sequence has no frame_full.
std::optional<MonocularFrame> read_monocular_frame(const io::H5Store& store, const std::string& id,
                                                   std::string* reason);

// The camera's depth (z) map as ranges from the camera centre: each pixel's
// ray through `camera` (intrinsics of the source frame, which the map
// downscales by source_width / map width).
cv::Mat range_from_depth(const cv::Mat& depth_m, const io::CameraIntrinsics& camera,
                         int source_width, int source_height);

struct MonocularEstimate {
  std::optional<double> range_m;  // at the object; none when there is no mask or no depth there
  std::string reason;             // why there is none
  cv::Mat network;                // the network's map in its own space
  cv::Mat depth_m;                // … as metric depth (aligned when it is not)
  std::string alignment;          // "none", or how a relative / inverse map was aligned
  std::optional<vision::DepthMapMetrics> map;  // on the LiDAR pixels, when there is a scan
};

// The network's map (in the space `output` names) aligned to the frame's
// LiDAR map on its static pixels (those off the object): depth outputs by the
// median ratio, inverse ones by a robust scale-and-shift fit. Empty, with
// the reason, without a LiDAR map or a fit.
cv::Mat align_to_lidar(const cv::Mat& network, vision::MonocularOutput output,
                       const MonocularFrame& frame, std::string* reason = nullptr);

// Relative outputs are scaled by the median ratio to the LiDAR map on its
// static pixels (those off the object), inverse outputs fitted in scale and
// shift to them: the evaluation's oracle alignment, which the table names.
MonocularEstimate estimate_monocular(const infer::MonocularDepth& net, const MonocularFrame& frame,
                                     const io::CameraIntrinsics& camera);

// One frame's map metrics, for maps.csv and the table.
struct MapRow {
  std::string method, sequence, clip_id;
  double distance_m = 0;
  std::string alignment;
  vision::DepthMapMetrics metrics;
};

// Written under a temporary name and renamed.
void write_map_rows(const std::filesystem::path& path, const std::vector<MapRow>& rows);
// Per method, overall and per distance band (upper edges `bands_m`: {10, 30}
// gives < 10 m, 10–30 m, ≥ 30 m): the per-frame metrics averaged over
// frames, as the depth literature reports them.
std::string map_table_markdown(const std::vector<MapRow>& rows,
                               const std::vector<double>& bands_m = {10, 30});

}  // namespace fbd::eval
