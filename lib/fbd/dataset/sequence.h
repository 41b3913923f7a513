#pragma once
// One collision sequence as the builder stores it: the frames of a short
// window around a collision (full-frame downscale and a square crop around the
// moving object), their real timestamps, the window's audio, labels, masks,
// distance and clip metadata.
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fbd/dataset/names.h"
#include "fbd/io/manifest.h"

namespace fbd::dataset {

// One detected video collision at one frame rate (a row of events.csv).
struct EventRow {
  std::string clip_id;
  int fps = 0;
  int event = 0;         // index within the sequence's detections
  double t_video_s = 0;  // contact time on the clip's own timeline
  double uncertainty_s = 0;
  std::string quality;    // good, fair, poor
  int frame_before = -1;  // indices into the fps variant's frames
  int frame_after = -1;
  std::string flow_backend;  // "none" when the centroid was followed
  std::string track;         // centroid or flow (docs/video-events.md)
  std::string fit;           // shared, linear or quadratic
};

struct Sequence {
  std::string id;  // "<clip_id>" or "<clip_id>_<k>" for the k-th window of a clip
  std::string clip_id;
  int window_index = 0;
  Split split = Split::kTrain;
  io::ManifestEntry entry;

  // Distance to the collision and where it came from.
  double distance_m = 0;
  std::string distance_source;  // lidar or manifest
  double anchor_range_m = 0, anchor_spread_m = 0;

  // Clip metadata.
  double device_fps = 0;
  int source_width = 0, source_height = 0, rotation_deg = 0;
  std::string time_mapping;

  // Frames (source rate) and what was derived from them.
  std::vector<double> t_video_s;
  cv::Mat full;                          // BGR downscale of the whole frame nearest the collision
  int full_frame = 0;                    // which frame that is
  std::vector<cv::Mat> crop;             // BGR crop_size × crop_size around the moving object
  std::vector<cv::Mat> crop_mask;        // CV_8UC1 0/1 in crop coordinates (empty frames: zeros)
  cv::Rect crop_box;                     // in source pixels
  std::vector<uint8_t> collision_label;  // 1 where [T(n−1), T(n+1)] holds the impact onset
  std::map<int, std::vector<int>> fps_frames;  // fps variant → indices into the frames

  // Audio of the window, and the detected impact onset(s) on the clip timeline.
  std::vector<float> audio;
  int audio_rate_hz = 48000;
  double audio_t0_s = 0;
  std::vector<double> onsets_s;
  double a_impact_t0_s = 0;      // start of the impact clip A_impact (clip timeline)
  double t_collision_est_s = 0;  // collision time estimated from the sound and the distance

  // Video collision time per fps variant: detected, or from truth when asked.
  std::vector<EventRow> events;
  std::map<int, double> video_time_s;  // fps → collision time used for depth samples
  VideoTimeSource video_time_source = VideoTimeSource::kDetected;

  cv::Mat depth_map;  // CV_32FC1 sparse LiDAR depth at the full-frame downscale size; empty without
                      // a scan
  double mask_iou = -1;  // against truth masks when they exist, else −1
};

}  // namespace fbd::dataset
