#pragma once
// The store's layout in one place (docs/formats.md, store.h5): its version,
// the names of its groups, datasets and attributes, and how optical flow is
// quantised. The builder writes with these names and the training loader
// reads with them, so the two cannot drift apart.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace fbd::dataset::schema {

// 2: flow as int16 with a scale; one full-frame downscale per sequence; a
// single pair's image is its sequence's frames_crop[frame] (no copy).
inline constexpr int kSchemaVersion = 2;
inline constexpr const char* kFormat = "fbd-store";

// Groups.
inline constexpr const char* kSequences = "/sequences";
inline constexpr const char* kSequenceIndex = "/index/sequences";
inline std::string sequence(const std::string& id) {
  return std::string(kSequences) + "/" + id;
}
inline std::string pairs(const std::string& split) {
  return "/pairs/" + split;
}
inline std::string multi(const std::string& split) {
  return "/multi/" + split;
}
inline std::string depth(const std::string& split) {
  return "/depth/" + split;
}

// Datasets of a sequence.
inline constexpr const char* kTimes = "t_video_s";
inline constexpr const char* kFrameFull = "frame_full";
inline constexpr const char* kFramesCrop = "frames_crop";
inline constexpr const char* kMaskCrop = "mask_crop";
inline constexpr const char* kCollisionLabel = "collision_label";
inline constexpr const char* kAudio = "audio";
inline constexpr const char* kImpactAudio = "a_impact";
inline constexpr const char* kOnsets = "onsets_s";
inline constexpr const char* kDepthMap = "depth_map";
inline constexpr const char* kVideoTimeFps = "video_time_fps";
inline constexpr const char* kVideoTime = "video_time_s";
inline constexpr const char* kFpsFrames = "fps";

// Datasets of a pair set (/pairs/<split>, /multi/<split>).
inline constexpr const char* kRgb = "rgb";  // multi-collision pairs only
inline constexpr const char* kFlow = "flow";
inline constexpr const char* kMask = "mask";
inline constexpr const char* kLabel = "label";
inline constexpr const char* kKind = "kind";
inline constexpr const char* kFrame = "frame";
inline constexpr const char* kSequence = "sequence";
inline constexpr const char* kAudioSequence = "audio_sequence";

// Attributes.
inline constexpr const char* kFlowScaleAttr = "flow_scale_px";  // flow (px) = stored · scale
inline constexpr const char* kFrameFullIndexAttr = "frame_full_index";

// Flow in pixels ↔ the stored int16: steps of 1/64 px up to ±512 px, far
// finer than the flow's own error and beyond any motion inside a crop.
inline constexpr double kFlowScalePx = 1.0 / 64.0;
cv::Mat quantise_flow(const cv::Mat& flow_px);   // CV_32FC2 → CV_16SC2, saturating
cv::Mat dequantise_flow(const cv::Mat& stored);  // CV_16SC2 → CV_32FC2 pixels

}  // namespace fbd::dataset::schema
