#pragma once
// The dataset's names, parsed once into enums: which side of the split a
// recording is on, where a sequence's video collision time came from, and
// whether a clip was built. Files keep the names; code compares enums.
#include <string>
#include <vector>

namespace fbd::dataset {

enum class Split { kTrain, kTest };
inline constexpr Split kSplits[] = {Split::kTrain, Split::kTest};
std::string to_string(Split split);
// "train" or "test"; throws fbd::Error (input) naming it and the valid names.
Split parse_split(const std::string& name);

enum class VideoTimeSource { kDetected, kOracle, kManual };
std::string to_string(VideoTimeSource source);
VideoTimeSource parse_video_time_source(const std::string& name);
// The names in enum order (the store's HDF5 enum attribute).
const std::vector<std::string>& video_time_source_names();

enum class ClipStatus { kOk, kFailed };
std::string to_string(ClipStatus status);
ClipStatus parse_clip_status(const std::string& name);

}  // namespace fbd::dataset
