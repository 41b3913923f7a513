#pragma once
// Hand labels that replace the automatic ones for some clips (the study
// labelled by hand; we label automatically and let users correct it).
//
// CSV with a header: clip_id, t_onset_s[, t_video_s] — one row per collision.
// t_onset_s is the impact sound's onset on the clip's timeline; it replaces
// the detected onsets of that clip (windows and collision-frame labels follow
// from it). t_video_s, when given, is the collision time in the video and
// replaces the detected one for every frame-rate variant (marked "manual").
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fbd/vision/object_box.h"

namespace fbd::dataset {

struct CollisionLabel {
  double t_onset_s = 0;
  std::optional<double> t_video_s;
};

using LabelOverrides = std::map<std::string, std::vector<CollisionLabel>>;

// Throws fbd::Error (input) naming the file, line and column for bad rows.
LabelOverrides read_label_overrides(const std::filesystem::path& path);

// Hand-drawn object boxes (source pixels) at some frame times of a clip,
// CSV: clip_id, t_video_s, x, y, width, height. The object's mask in each
// frame is then confined to the box interpolated between the nearest given
// times (the automatic foreground inside it, or the whole box where none).
using vision::ObjectBox;
using BoxOverrides = std::map<std::string, std::vector<ObjectBox>>;

BoxOverrides read_box_overrides(const std::filesystem::path& path);
using vision::box_at;

}  // namespace fbd::dataset
