#include "fbd/infer/scene_depth.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"
#include "fbd/infer/monocular_depth.h"
#include "fbd/vision/depth_map_metrics.h"

namespace fbd::infer {
namespace fs = std::filesystem;

namespace {

// The decoded frame nearest `t_s` (RGB), or nothing past the clip's ends.
std::optional<cv::Mat> frame_near(io::MediaReader& reader, double t_s, double* t_frame_s) {
  // Half a frame at the lowest rate a phone records either side is enough.
  constexpr double kReach_s = 0.05;
  std::optional<cv::Mat> best;
  double best_dt = 1e300;
  reader.for_each_frame(
      [&](io::VideoFrame& f) {
        const double dt = std::abs(f.t_s - t_s);
        if (dt < best_dt) {
          best_dt = dt;
          *t_frame_s = f.t_s;
          best = f.bgr.clone();
        }
        return f.t_s <= t_s + kReach_s;
      },
      t_s - kReach_s, t_s + kReach_s);
  if (best) cv::cvtColor(*best, *best, cv::COLOR_BGR2RGB);
  return best;
}

// Length of the camera ray through source pixel (u, v) per unit of depth z.
double ray_per_depth(const io::CameraIntrinsics& camera, double u, double v) {
  const double a = (u - camera.cx_px) / camera.fx_px, b = (v - camera.cy_px) / camera.fy_px;
  return std::sqrt(1 + a * a + b * b);
}

}  // namespace

SceneDepth anchor_scene_depth(const MonocularDepth& net, io::MediaReader& reader,
                              const io::CameraIntrinsics& camera,
                              const std::vector<SceneImpact>& impacts,
                              const SceneDepthOptions& options) {
  SceneDepth out;
  if (impacts.empty()) {
    out.reason = "no impact with a depth to anchor the map on";
    return out;
  }
  const io::MediaInfo& info = reader.info();
  const int source_w = info.video->width, source_h = info.video->height;
  const int w = options.frame_width_px > 0 ? options.frame_width_px : source_w;
  const int h =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(source_h) * w / source_w)));
  const double k = static_cast<double>(w) / source_w;
  std::vector<vision::SceneAnchor> anchors;
  std::vector<cv::Mat> maps;
  std::vector<cv::Mat> frames;
  std::vector<double> times;
  for (const SceneImpact& impact : impacts) {
    if (impact.box_px.empty() || !(impact.range_m > 0)) continue;
    double t_frame_s = 0;
    const std::optional<cv::Mat> frame = frame_near(reader, impact.t_video_s, &t_frame_s);
    if (!frame) continue;
    cv::Mat rgb;
    cv::resize(*frame, rgb, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    const cv::Mat map = net.predict(rgb);
    // The box in the network's frame, as the object's mask.
    const cv::Rect box(static_cast<int>(std::floor(impact.box_px.x * k)),
                       static_cast<int>(std::floor(impact.box_px.y * k)),
                       std::max(1, static_cast<int>(std::lround(impact.box_px.width * k))),
                       std::max(1, static_cast<int>(std::lround(impact.box_px.height * k))));
    const cv::Rect inside = box & cv::Rect(0, 0, w, h);
    if (inside.area() == 0) continue;
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
    mask(inside).setTo(1);
    const double value =
        vision::median_in_mask(map, vision::anchor_region_pixels(mask, options.region));
    if (!std::isfinite(value)) continue;
    // The impact's range along its ray → the map's depth along the axis.
    const cv::Point2d centre(impact.box_px.x + 0.5 * impact.box_px.width,
                             impact.box_px.y + 0.5 * impact.box_px.height);
    anchors.push_back({value, impact.range_m / ray_per_depth(camera, centre.x, centre.y), 1.0});
    out.impacts.push_back(impact.index);
    maps.push_back(map);
    frames.push_back(rgb);
    times.push_back(t_frame_s);
  }
  if (anchors.empty()) {
    out.reason = "no impact whose object the network could be read at";
    return out;
  }
  out.fit = vision::fit_scene_anchor(net.output(), anchors);
  if (!out.fit.ok()) {
    out.reason = out.fit.reason;
    return out;
  }
  out.frame_index = out.impacts.front();
  out.t_frame_s = times.front();
  out.rgb = frames.front();
  out.depth_m = vision::apply_scene_anchor(out.fit, maps.front());
  return out;
}

namespace {

enum class DepthMapFormat { kPng16, kTiffFloat };

DepthMapFormat depth_map_format(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return DepthMapFormat::kPng16;
  if (ext == ".tif" || ext == ".tiff") return DepthMapFormat::kTiffFloat;
  throw_input_error(path.string(),
                    "a depth map is written as .png (16-bit, depth × 256) or .tif/.tiff (float m)");
}

}  // namespace

void check_depth_map_path(const fs::path& path) {
  depth_map_format(path);
}

void write_depth_map(const fs::path& path, const cv::Mat& depth_m) {
  const DepthMapFormat format = depth_map_format(path);
  if (depth_m.type() != CV_32FC1 || depth_m.empty())
    throw_input_error(path.string(), "the depth map to write is not a float map");
  cv::Mat image;
  if (format == DepthMapFormat::kPng16) {
    // Depths beyond 256 m saturate; no depth stays 0.
    cv::Mat scaled = depth_m * 256.0;
    scaled.setTo(0, ~(depth_m > 0));
    scaled.convertTo(image, CV_16UC1);  // rounds and saturates
  } else {
    image = depth_m;
  }
  const fs::path tmp = path.parent_path() / (".tmp." + path.filename().string());
  bool written = false;
  try {
    if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
    written = cv::imwrite(tmp.string(), image);
  } catch (const std::exception&) {  // a path through a file; OpenCV's own refusals
    written = false;
  }
  if (!written) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw_input_error(path.string(), "cannot be written");
  }
  fs::rename(tmp, path);
}

}  // namespace fbd::infer
