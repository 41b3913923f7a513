#include "fbd/eval/monocular_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/vision/scene_anchor.h"

namespace fbd::eval {

namespace schema = dataset::schema;

namespace {

// At most this many LiDAR pixels anchor an inverse map's alignment: the
// fit's cost grows with them, and a few thousand pin two numbers.
constexpr int kAlignmentPixels = 4000;

cv::Rect parse_box(const std::string& text) {
  std::stringstream in(text);
  int v[4] = {0, 0, 0, 0};
  char comma = 0;
  in >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3];
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace

std::optional<MonocularFrame> read_monocular_frame(const io::H5Store& store, const std::string& id,
                                                   std::string* reason) {
  const std::string g = schema::sequence(id);
  if (!store.exists(g + "/" + schema::kFrameFull)) {
    if (reason) *reason = "the sequence has no frame_full";
    return std::nullopt;
  }
  MonocularFrame f;
  io::Dims dims;
  const std::vector<uint8_t> rgb = store.read<uint8_t>(g + "/" + schema::kFrameFull, &dims);
  const int h = static_cast<int>(dims.at(0)), w = static_cast<int>(dims.at(1));
  f.rgb = cv::Mat(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.data())).clone();
  if (store.exists(g + "/" + schema::kDepthMap)) {
    const std::vector<float> d = store.read<float>(g + "/" + schema::kDepthMap);
    f.depth_map_m = cv::Mat(h, w, CV_32FC1, const_cast<float*>(d.data())).clone();
  }
  f.source_width = static_cast<int>(store.attr_int(g, schema::kSourceWidth));
  f.source_height = static_cast<int>(store.attr_int(g, schema::kSourceHeight));
  f.object_mask = cv::Mat::zeros(h, w, CV_8UC1);
  if (store.exists(g + "/" + schema::kMaskCrop) && store.has_attr(g, "crop_box") &&
      store.has_attr(g, schema::kFrameFullIndexAttr) && f.source_width > 0) {
    const int64_t index = store.attr_int(g, schema::kFrameFullIndexAttr);
    io::Dims md;
    const std::vector<uint8_t> mask =
        store.read_rows<uint8_t>(g + "/" + schema::kMaskCrop, static_cast<uint64_t>(index), 1, &md);
    const int c = static_cast<int>(md.at(1));
    const cv::Mat crop(c, c, CV_8UC1, const_cast<uint8_t*>(mask.data()));
    // The crop box in source pixels → the downscaled frame.
    const double k = static_cast<double>(w) / f.source_width;
    const cv::Rect box = parse_box(store.attr_string(g, schema::kCropBox));
    const cv::Rect scaled(static_cast<int>(std::lround(box.x * k)),
                          static_cast<int>(std::lround(box.y * k)),
                          std::max(1, static_cast<int>(std::lround(box.width * k))),
                          std::max(1, static_cast<int>(std::lround(box.height * k))));
    cv::Mat resized;
    cv::resize(crop, resized, scaled.size(), 0, 0, cv::INTER_NEAREST);
    const cv::Rect inside = scaled & cv::Rect(0, 0, w, h);
    if (inside.area() > 0) resized(inside - scaled.tl()).copyTo(f.object_mask(inside));
  }
  return f;
}

cv::Mat range_from_depth(const cv::Mat& depth_m, const io::CameraIntrinsics& camera,
                         int source_width, int source_height) {
  cv::Mat out(depth_m.size(), CV_32FC1);
  const double sx = static_cast<double>(source_width) / depth_m.cols;
  const double sy = static_cast<double>(source_height) / depth_m.rows;
  for (int y = 0; y < depth_m.rows; ++y)
    for (int x = 0; x < depth_m.cols; ++x) {
      // The pixel's centre in source pixels, then its ray's length per unit z.
      const double u = (x + 0.5) * sx - 0.5, v = (y + 0.5) * sy - 0.5;
      const double a = (u - camera.cx_px) / camera.fx_px, b = (v - camera.cy_px) / camera.fy_px;
      out.at<float>(y, x) =
          static_cast<float>(depth_m.at<float>(y, x) * std::sqrt(1 + a * a + b * b));
    }
  return out;
}

cv::Mat align_to_lidar(const cv::Mat& network, vision::MonocularOutput output,
                       const MonocularFrame& frame, std::string* reason) {
  auto fail = [&](const std::string& why) {
    if (reason) *reason = why;
    return cv::Mat();
  };
  if (frame.depth_map_m.empty()) return fail("there is no LiDAR map to align the network's map to");
  const cv::Mat static_pixels = (frame.depth_map_m > 0) & (frame.object_mask == 0);
  if (output != vision::MonocularOutput::kInverseDepth) {
    const double s = vision::median_ratio_scale(network, frame.depth_map_m, static_pixels);
    if (!std::isfinite(s)) return fail("no LiDAR pixel to align the network's map with");
    return network * s;
  }
  std::vector<cv::Point> pixels;
  cv::findNonZero(static_pixels, pixels);
  std::vector<vision::SceneAnchor> anchors;
  const size_t step = std::max<size_t>(1, pixels.size() / kAlignmentPixels);
  for (size_t i = 0; i < pixels.size(); i += step)
    anchors.push_back({network.at<float>(pixels[i]), frame.depth_map_m.at<float>(pixels[i]), 1});
  const vision::SceneAnchorFit fit = vision::fit_scene_anchor(output, anchors);
  if (!fit.ok())
    return fail("the inverse depth map cannot be aligned to the LiDAR map: " + fit.reason);
  return vision::apply_scene_anchor(fit, network);
}

MonocularEstimate estimate_monocular(const infer::MonocularDepth& net, const MonocularFrame& frame,
                                     const io::CameraIntrinsics& camera) {
  MonocularEstimate e;
  e.network = net.predict(frame.rgb);
  const bool scanned = !frame.depth_map_m.empty();
  if (net.output() == vision::MonocularOutput::kMetricDepth) {
    e.depth_m = e.network;
    e.alignment = "none";
  } else {
    e.depth_m = align_to_lidar(e.network, net.output(), frame, &e.reason);
    if (e.depth_m.empty()) return e;
    e.alignment = net.output() == vision::MonocularOutput::kInverseDepth
                      ? "scale and shift of inverse depth to the LiDAR map"
                      : "median ratio to the LiDAR map";
  }
  if (scanned) e.map = vision::depth_map_metrics(e.depth_m, frame.depth_map_m);
  if (cv::countNonZero(frame.object_mask) == 0) {
    e.reason = "no object mask at the collision frame";
    return e;
  }
  const cv::Mat range =
      range_from_depth(e.depth_m, camera, frame.source_width, frame.source_height);
  const double r = vision::median_in_mask(range, frame.object_mask);
  if (!std::isfinite(r)) {
    e.reason = "the network gives no depth inside the object's mask";
    return e;
  }
  e.range_m = r;
  return e;
}

void write_map_rows(const std::filesystem::path& path, const std::vector<MapRow>& rows) {
  std::string csv =
      "method,sequence,clip_id,distance_m,alignment,pixels,abs_rel,sq_rel,rmse_m,rmse_log,delta1,"
      "delta2,delta3\n";
  char buf[256];
  for (const MapRow& r : rows) {
    const vision::DepthMapMetrics& m = r.metrics;
    std::snprintf(buf, sizeof buf, ",%.3f,\"%s\",%zu,%.5f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f\n",
                  r.distance_m, r.alignment.c_str(), m.pixels, m.abs_rel, m.sq_rel, m.rmse_m,
                  m.rmse_log, m.delta1, m.delta2, m.delta3);
    csv += r.method + "," + r.sequence + "," + r.clip_id + buf;
  }
  write_text_file_atomic(path, csv);
}

std::string map_table_markdown(const std::vector<MapRow>& rows,
                               const std::vector<double>& bands_m) {
  struct Band {
    std::string name;
    double lo, hi;
  };
  std::vector<Band> bands{{"all", 0, 1e9}};
  double lo = 0;
  for (double edge : bands_m) {
    char name[64];
    if (lo == 0)
      std::snprintf(name, sizeof name, "< %g m", edge);
    else
      std::snprintf(name, sizeof name, "%g–%g m", lo, edge);
    bands.push_back({name, lo, edge});
    lo = edge;
  }
  if (!bands_m.empty()) {
    char name[64];
    std::snprintf(name, sizeof name, "≥ %g m", lo);
    bands.push_back({name, lo, 1e9});
  }
  std::vector<std::string> methods;
  for (const MapRow& r : rows)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
  std::string md =
      "Depth maps on the LiDAR pixels of the collision frame (per-frame metrics averaged over "
      "frames; no median scaling unless the alignment says so):\n\n"
      "| method | distance | frames | abs_rel | sq_rel | rmse (m) | rmse_log | δ<1.25 | δ<1.25² | "
      "δ<1.25³ | alignment |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (const std::string& method : methods)
    for (const Band& b : bands) {
      vision::DepthMapMetricSums sums;
      std::string alignment;
      for (const MapRow& r : rows)
        if (r.method == method && r.distance_m >= b.lo && r.distance_m < b.hi) {
          sums.add(r.metrics);
          alignment = r.alignment;
        }
      const vision::DepthMapMetrics m = sums.mean();
      if (m.images == 0) continue;
      std::snprintf(buf, sizeof buf,
                    "| %s | %s | %zu | %.3f | %.3f | %.2f | %.3f | %.3f | %.3f | %.3f | %s |\n",
                    method.c_str(), b.name.c_str(), m.images, m.abs_rel, m.sq_rel, m.rmse_m,
                    m.rmse_log, m.delta1, m.delta2, m.delta3, alignment.c_str());
      md += buf;
    }
  return md;
}

}  // namespace fbd::eval
