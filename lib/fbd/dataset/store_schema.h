#pragma once
// The store's layout in one place (docs/formats.md, store.h5): its version,
// the names of its groups, datasets and attributes, and how optical flow is
// quantised. The builder writes with these names and the training loader
// reads with them, so the two cannot drift apart.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "fbd/io/h5_store.h"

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

// ... of a multi-collision pair set: the pairs' multi-sequence and impact,
// and per multi-sequence (rows of kMultiSequence) its fields (K = 3 columns).
inline constexpr const char* kMultiSequence = "multi_sequence";
inline constexpr const char* kImpact = "impact";
inline constexpr const char* kSeqBase = "seq_base";
inline constexpr const char* kSeqCollisions = "seq_collisions";
inline constexpr const char* kSeqSimilar = "seq_similar";
inline constexpr const char* kSeqImpactSequence = "seq_impact_sequence";
inline constexpr const char* kSeqTCollision = "seq_t_collision_s";
inline constexpr const char* kSeqTOnset = "seq_t_onset_s";
inline constexpr const char* kSeqOverlapped = "seq_overlapped";
inline constexpr const char* kPairCountTargetAttr = "pair_count_target";
// Datasets of a depth set (/depth/<split>), besides kAudio and kSequence.
inline constexpr const char* kVideoSample = "video_sample";  // the video time's audio index
inline constexpr const char* kDepthFps = "fps";              // the rate the video time is of
inline constexpr const char* kDistance = "distance_m";       // also a sequence attribute
inline constexpr const char* kOracleVideoTime = "oracle_video_time";
inline constexpr const char* kVideoSampleMeaningAttr = "video_sample_meaning";

// Attributes of the store's root.
inline constexpr const char* kFormatAttr = "format";
inline constexpr const char* kSchemaVersionAttr = "schema_version";
inline constexpr const char* kToolAttr = "tool";
inline constexpr const char* kConfigAttr = "config";  // the build's settings, as TOML
// Attributes of a sequence: text, real and integer ones (the assembly copies
// each kind as it is).
inline constexpr const char* kClipId = "clip_id";
inline constexpr const char* kSplit = "split";
inline constexpr const char* kObject = "object";
inline constexpr const char* kMaterial = "material";
inline constexpr const char* kMotion = "motion";
inline constexpr const char* kEnvironment = "environment";
inline constexpr const char* kScene = "scene";
inline constexpr const char* kDistanceSource = "distance_source";
inline constexpr const char* kTimeMapping = "time_mapping";
inline constexpr const char* kSourceVideo = "source_video";
inline constexpr const char* kCropBox = "crop_box";  // "x,y,w,h" in source pixels
inline constexpr const char* kAnchorRange = "anchor_range_m";
inline constexpr const char* kAnchorSpread = "anchor_spread_m";
inline constexpr const char* kDeviceFps = "device_fps";
inline constexpr const char* kAudioStart = "audio_t0_s";
inline constexpr const char* kImpactAudioStart = "a_impact_t0_s";
inline constexpr const char* kCollisionEstimate = "t_collision_est_s";
inline constexpr const char* kMaskIou = "mask_iou";
inline constexpr const char* kWindowIndex = "window_index";
inline constexpr const char* kSourceWidth = "source_width";
inline constexpr const char* kSourceHeight = "source_height";
inline constexpr const char* kRotation = "rotation_deg";
inline constexpr const char* kAudioRateAttr = "audio_rate_hz";  // also of pair and depth sets
inline constexpr const char* kVideoTimeSourceAttr = "video_time_source";  // an enum
inline constexpr const char* kFlowScaleAttr = "flow_scale_px";  // flow (px) = stored · scale
inline constexpr const char* kFrameFullIndexAttr = "frame_full_index";
inline constexpr std::array<const char*, 10>
    kSequenceTextAttrs = {kClipId,      kSplit,       kObject,         kMaterial,
                          kMotion,      kEnvironment, kDistanceSource, kTimeMapping,
                          kSourceVideo, kCropBox};  // and kScene, which older part files lack
inline constexpr std::array<const char*, 8> kSequenceRealAttrs = {
    kDistance,   kAnchorRange,      kAnchorSpread,      kDeviceFps,
    kAudioStart, kImpactAudioStart, kCollisionEstimate, kMaskIou};
inline constexpr std::array<const char*, 6> kSequenceIntAttrs = {
    kWindowIndex, kSourceWidth, kSourceHeight, kRotation, kAudioRateAttr, kFrameFullIndexAttr};

// A sequence's datasets and their element types (kFpsFrames is a group of
// int32 frame lists, one per rate).
struct DatasetField {
  const char* name;
  io::H5Type type;
};
inline constexpr std::array<DatasetField, 11> kSequenceDatasets = {{
    {kTimes, io::H5Type::kFloat64},
    {kFrameFull, io::H5Type::kUInt8},
    {kFramesCrop, io::H5Type::kUInt8},
    {kMaskCrop, io::H5Type::kUInt8},
    {kCollisionLabel, io::H5Type::kUInt8},
    {kAudio, io::H5Type::kFloat32},
    {kImpactAudio, io::H5Type::kFloat32},
    {kOnsets, io::H5Type::kFloat64},
    {kDepthMap, io::H5Type::kFloat32},
    {kVideoTimeFps, io::H5Type::kInt32},
    {kVideoTime, io::H5Type::kFloat64},
}};
// The type of a sequence dataset; throws fbd::Error (internal) for a name
// the schema does not list.
io::H5Type sequence_dataset_type(const std::string& name);

// `group` + "/" + `name`.
inline std::string in(const std::string& group, const std::string& name) {
  return group + "/" + name;
}

// The builder's part files (one per clip, joined by the assembly) keep a
// clip's sequences and their pairs under these groups, with the store's
// names inside.
inline std::string part_sequence(const std::string& id) {
  return "/seq/" + id;
}
inline constexpr const char* kPartSequences = "/seq";
inline std::string part_pairs(const std::string& id) {
  return "/pairs/" + id;
}

// Flow in pixels ↔ the stored int16: steps of 1/64 px up to ±512 px, far
// finer than the flow's own error and beyond any motion inside a crop.
inline constexpr double kFlowScalePx = 1.0 / 64.0;
cv::Mat quantise_flow(const cv::Mat& flow_px);   // CV_32FC2 → CV_16SC2, saturating
cv::Mat dequantise_flow(const cv::Mat& stored);  // CV_16SC2 → CV_32FC2 pixels

}  // namespace fbd::dataset::schema
