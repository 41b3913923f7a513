#include "fbd/dataset/names.h"

#include "fbd/core/enum_names.h"

namespace fbd::dataset {
namespace {

constexpr EnumNames<Split, 2> kSplitNames = {{{Split::kTrain, "train"}, {Split::kTest, "test"}}};
constexpr EnumNames<VideoTimeSource, 3> kVideoTimeNames = {
    {{VideoTimeSource::kDetected, "detected"},
     {VideoTimeSource::kOracle, "oracle"},
     {VideoTimeSource::kManual, "manual"}}};
constexpr EnumNames<ClipStatus, 2> kStatusNames = {
    {{ClipStatus::kOk, "ok"}, {ClipStatus::kFailed, "failed"}}};

}  // namespace

std::string to_string(Split split) {
  return enum_name(kSplitNames, split);
}
Split parse_split(const std::string& name) {
  return parse_enum(kSplitNames, name, "split", "split");
}

std::string to_string(VideoTimeSource source) {
  return enum_name(kVideoTimeNames, source);
}
VideoTimeSource parse_video_time_source(const std::string& name) {
  return parse_enum(kVideoTimeNames, name, "video time source", "video_time_source");
}
const std::vector<std::string>& video_time_source_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [value, name] : kVideoTimeNames) n.push_back(name);
    return n;
  }();
  return names;
}

std::string to_string(ClipStatus status) {
  return enum_name(kStatusNames, status);
}
ClipStatus parse_clip_status(const std::string& name) {
  return parse_enum(kStatusNames, name, "clip status", "status");
}

}  // namespace fbd::dataset
