#pragma once
// The static scene the renderer draws, as the solids a simulated LiDAR scan
// ray-casts: the floor, the ceiling indoors, the backdrop where it is a wall
// or a facade (not where it is sky), the trees and the clutter. So the scan's
// depth maps hold what the camera sees. Moving distractors are left out: a
// scan of a static scene is recorded while nothing passes.
#include "fbd/sim/camera_model.h"
#include "fbd/sim/livox_scan.h"
#include "fbd/sim/scene.h"

namespace fbd::sim {

// The scene in the scan's frame (livox_scan.h: the world frame's axes renamed
// the Livox way), without an anchor.
ScanScene scan_scene_of(const SceneParams& params, const CameraModel& camera);

}  // namespace fbd::sim
