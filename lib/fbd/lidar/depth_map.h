#pragma once
// Sparse depth maps for the monocular-depth baseline: the merged static cloud
// projected into the camera, one depth per pixel where a return landed.
#include <cstddef>

#include <opencv2/core.hpp>

#include "fbd/io/point_cloud.h"
#include "fbd/io/rig.h"

namespace fbd::lidar {

struct DepthMapOptions {
  double min_depth_m = 0.1;  // closer points are the rig itself
  double max_depth_m = 1e9;
};

struct SparseDepthMap {
  cv::Mat depth_m;              // CV_32FC1, camera z in metres, 0 where no point landed
  size_t projected_points = 0;  // points that landed inside the image (before nearest-wins)
  size_t filled_pixels = 0;
};

// Points in the LiDAR frame go to the camera with the rig's extrinsic and
// through the pinhole intrinsics; a point lands on the pixel whose centre is
// nearest (pixel centres at integer coordinates). The nearest point wins a
// pixel, so foreground occludes what the LiDAR saw behind it.
// Throws fbd::Error (input) for intrinsics without a size or focal length.
SparseDepthMap project_depth_map(const io::PointCloud& cloud, const io::Rig& rig,
                                 const io::CameraIntrinsics& camera,
                                 const DepthMapOptions& options = {});

}  // namespace fbd::lidar
