#include "fbd/vision/optical_flow.h"

#include <atomic>
#include <functional>

#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>

#include "fbd/core/error.h"

namespace fbd::vision {

namespace {

struct BackendName {
  FlowBackend backend;
  const char* name;
};
constexpr BackendName kBackendNames[] = {
    {FlowBackend::kDis, "dis"},           {FlowBackend::kFarneback, "farneback"},
    {FlowBackend::kDeepFlow, "deepflow"}, {FlowBackend::kRlof, "rlof"},
    {FlowBackend::kDualTvl1, "dualtvl1"}, {FlowBackend::kRaft, "raft"},
};

cv::Mat to_gray(const cv::Mat& bgr) {
  if (bgr.channels() == 1) return bgr;
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

// The OpenCV dense flows share cv::DenseOpticalFlow; most want gray input,
// RLOF wants colour. Each flow gets an instance of its own: OpenCV's DIS
// keeps buffers between calls whose contents steer the next call on small
// crops (by pixels: test AFlowDoesNotDependOnTheFlowsComputedBefore), which
// made a clip's contacts depend on the clips timed before it.
using MakeDenseFlow = std::function<cv::Ptr<cv::DenseOpticalFlow>()>;

class OpenCvFlow : public OpticalFlow {
 public:
  OpenCvFlow(FlowBackend backend, MakeDenseFlow make, bool wants_colour)
      : backend_(backend), make_(std::move(make)), wants_colour_(wants_colour) {}

  cv::Mat compute(const cv::Mat& from_bgr, const cv::Mat& to_bgr) override {
    const cv::Ptr<cv::DenseOpticalFlow> impl = make_();
    cv::Mat flow;
    if (wants_colour_) {
      impl->calc(from_bgr, to_bgr, flow);
    } else {
      impl->calc(to_gray(from_bgr), to_gray(to_bgr), flow);
    }
    return flow;
  }
  FlowBackend backend() const override { return backend_; }

 private:
  FlowBackend backend_;
  MakeDenseFlow make_;
  bool wants_colour_;
};

int dis_preset(const std::string& name) {
  if (name == "ultrafast") return cv::DISOpticalFlow::PRESET_ULTRAFAST;
  if (name == "fast") return cv::DISOpticalFlow::PRESET_FAST;
  if (name == "medium") return cv::DISOpticalFlow::PRESET_MEDIUM;
  throw_input_error(name, "unknown DIS preset (valid: ultrafast, fast, medium)", "dis-preset");
}

std::atomic<detail::FlowFactory> g_raft_factory{nullptr};

}  // namespace

void detail::set_raft_factory(FlowFactory make) {
  g_raft_factory = make;
}

std::string to_string(FlowBackend backend) {
  for (const auto& b : kBackendNames)
    if (b.backend == backend) return b.name;
  return "unknown";
}

FlowBackend parse_flow_backend(const std::string& name) {
  for (const auto& b : kBackendNames)
    if (name == b.name) return b.backend;
  throw_input_error(
      name, "unknown flow backend (valid: dis, farneback, deepflow, rlof, dualtvl1, raft)", "flow");
}

std::vector<std::string> flow_backend_names() {
  std::vector<std::string> out;
  for (const auto& b : kBackendNames) out.push_back(b.name);
  return out;
}

cv::Mat OpticalFlow::compute_roi(const cv::Mat& from_bgr, const cv::Mat& to_bgr, cv::Rect roi) {
  if (from_bgr.size() != to_bgr.size())
    throw_input_error("optical flow", "the two frames differ in size");
  roi &= cv::Rect(0, 0, from_bgr.cols, from_bgr.rows);
  if (roi.width < 8 || roi.height < 8)
    throw_input_error("optical flow", "region of interest smaller than 8x8 pixels");
  // Copies, so backends that require continuous buffers get them.
  return compute(from_bgr(roi).clone(), to_bgr(roi).clone());
}

std::unique_ptr<OpticalFlow> make_optical_flow(const FlowOptions& options) {
  switch (options.backend) {
    case FlowBackend::kDis: {
      const int preset = dis_preset(options.dis_preset);
      return std::make_unique<OpenCvFlow>(
          FlowBackend::kDis, [preset] { return cv::DISOpticalFlow::create(preset); }, false);
    }
    case FlowBackend::kFarneback:
      // Finer than the defaults: objects are a few dozen pixels wide.
      return std::make_unique<OpenCvFlow>(
          FlowBackend::kFarneback,
          [] { return cv::FarnebackOpticalFlow::create(4, 0.5, false, 11, 5, 5, 1.1, 0); }, false);
    case FlowBackend::kDeepFlow:
      return std::make_unique<OpenCvFlow>(FlowBackend::kDeepFlow,
                                          cv::optflow::createOptFlow_DeepFlow, false);
    case FlowBackend::kRlof:
      return std::make_unique<OpenCvFlow>(FlowBackend::kRlof, cv::optflow::createOptFlow_DenseRLOF,
                                          true);
    case FlowBackend::kDualTvl1:
      return std::make_unique<OpenCvFlow>(FlowBackend::kDualTvl1,
                                          cv::optflow::createOptFlow_DualTVL1, false);
    case FlowBackend::kRaft:
      if (const detail::FlowFactory make = g_raft_factory.load()) return make(options);
      throw_input_error("raft",
                        "this program links no LibTorch, so it has no raft flow backend (use "
                        "dis, farneback, deepflow, rlof or dualtvl1)",
                        "flow");
  }
  throw_internal_error("optical flow", "unhandled backend");
}

}  // namespace fbd::vision
