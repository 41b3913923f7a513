#include "fbd/eval/scene_depth_eval.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/vision/depth_map_metrics.h"

namespace fbd::eval {

namespace {

// The network's value and the anchor's depth (camera z) at one impact.
std::optional<vision::SceneAnchor> anchor_of(const SceneFrame& f, double range_m,
                                             AnchorRegion region) {
  if (cv::countNonZero(f.frame.object_mask) == 0) return std::nullopt;
  const double value =
      vision::median_in_mask(f.network, vision::anchor_region_pixels(f.frame.object_mask, region));
  // The anchor measures a range; the map holds z along the optical axis.
  const cv::Mat ones(f.network.size(), CV_32FC1, cv::Scalar(1.0f));
  const double ray = vision::median_in_mask(
      range_from_depth(ones, f.camera, f.frame.source_width, f.frame.source_height),
      f.frame.object_mask);
  if (!std::isfinite(value) || !std::isfinite(ray) || !(range_m > 0)) return std::nullopt;
  return vision::SceneAnchor{value, range_m / ray, 1.0};
}

}  // namespace

SceneDepthResult evaluate_scene_depth(const std::string& method, const std::string& anchor,
                                      const std::vector<SceneFrame>& frames,
                                      const std::map<std::string, double>& anchor_range_m,
                                      AnchorRegion region) {
  SceneDepthResult out;
  std::map<std::string, std::vector<const SceneFrame*>> by_clip;  // by scene
  for (const SceneFrame& f : frames)
    by_clip[f.scene.empty() ? f.clip_id : "scene " + f.scene].push_back(&f);
  const std::string anchored_name = method + " anchored (" + anchor + ")";
  const std::string oracle_name = method + " LiDAR-aligned (oracle)";
  for (const auto& [clip, clip_frames] : by_clip) {
    std::vector<vision::SceneAnchor> anchors;
    for (const SceneFrame* f : clip_frames) {
      const auto it = anchor_range_m.find(f->sequence);
      if (it == anchor_range_m.end()) continue;
      if (const auto a = anchor_of(*f, it->second, region)) anchors.push_back(*a);
    }
    const vision::SceneAnchorFit fit =
        vision::fit_scene_anchor(clip_frames.front()->output, anchors);
    if (!fit.ok())
      out.failures.push_back(clip + ": " +
                             (anchors.empty()
                                  ? "no impact with a " + anchor + " depth and an object mask"
                                  : fit.reason));
    for (const SceneFrame* f : clip_frames) {
      if (f->frame.depth_map_m.empty()) continue;
      ++out.frames;
      auto add = [&](const std::string& name, const std::string& alignment, const cv::Mat& map) {
        if (map.empty()) return;
        out.rows.push_back({name, f->sequence, f->clip_id, f->distance_m, alignment,
                            vision::depth_map_metrics(map, f->frame.depth_map_m)});
      };
      if (f->output == vision::MonocularOutput::kMetricDepth) add(method, "none", f->network);
      if (fit.ok()) {
        ++out.anchored;
        const cv::Mat anchored = vision::apply_scene_anchor(fit, f->network);
        add(anchored_name,
            std::to_string(fit.anchors_used) + " impact(s) of the " +
                (f->scene.empty() ? "recording" : "scene") + ", " +
                (fit.shift != 0 ? "scale and shift" : "scale"),
            anchored);
        if (out.example_rgb.empty() || f->distance_m > 10) {  // prefer a scene beyond 10 m
          out.example_rgb = f->frame.rgb;
          out.example_anchored_m = anchored;
          out.example_lidar_m = f->frame.depth_map_m;
        }
      }
      add(oracle_name, "the LiDAR map's static pixels",
          align_to_lidar(f->network, f->output, f->frame));
    }
  }
  return out;
}

void write_scene_depth_experiment(const Experiment& e, const std::vector<EventRow>& rows,
                                  int anchor_fps,
                                  const std::map<std::string, std::vector<SceneFrame>>& frames,
                                  const std::filesystem::path& dir, const std::string& header,
                                  const std::string& footer) {
  // The anchor's depths at its rate, per stored sequence.
  std::map<std::string, double> anchor_m;
  for (const EventRow& r : rows)
    if (r.method == e.anchor && r.fps == anchor_fps && r.est_m && !r.sequence.empty())
      anchor_m[r.sequence] = *r.est_m;
  std::string md =
      "## " + e.title + "\n\n" + header + ". Anchors: " + e.anchor + " at " +
      std::to_string(anchor_fps) + " fps, the network read " +
      (e.anchor_region == AnchorRegion::kObject ? "inside the object's mask"
                                                : "on the surface just below the object") +
      ".\n\n";
  std::vector<MapRow> scene_rows;
  for (const std::string& m : e.methods) {
    const auto f = frames.find(m);
    if (f == frames.end()) continue;
    const SceneDepthResult result =
        evaluate_scene_depth(m, e.anchor, f->second, anchor_m, e.anchor_region);
    scene_rows.insert(scene_rows.end(), result.rows.begin(), result.rows.end());
    md += m + ": " + std::to_string(result.anchored) + " of " + std::to_string(result.frames) +
          " frames with a LiDAR map anchored";
    md += result.failures.empty() ? ".\n" : "; not anchored:\n";
    for (const std::string& why : result.failures) md += "- " + why + "\n";
    md += "\n";
    write_scene_picture(dir / ("scene-" + m + ".png"), result);
  }
  write_map_rows(dir / "maps.csv", scene_rows);
  md += map_table_markdown(scene_rows, e.distance_bands_m);
  write_text_file_atomic(dir / "table.md", md + footer);
}

void write_scene_picture(const std::filesystem::path& path, const SceneDepthResult& result) {
  if (result.example_rgb.empty()) return;
  double far_m = 1;
  cv::minMaxLoc(result.example_lidar_m, nullptr, &far_m);
  auto colour = [&](const cv::Mat& depth) {
    cv::Mat lin, out;
    cv::Mat(cv::min(depth, far_m) * (255.0 / far_m)).convertTo(lin, CV_8UC1);
    cv::applyColorMap(255 - lin, out, cv::COLORMAP_TURBO);
    out.setTo(cv::Scalar(0, 0, 0), depth <= 0);
    return out;
  };
  cv::Mat bgr;
  cv::cvtColor(result.example_rgb, bgr, cv::COLOR_RGB2BGR);
  cv::Mat row;
  cv::hconcat(
      std::vector<cv::Mat>{bgr, colour(result.example_anchored_m), colour(result.example_lidar_m)},
      row);
  cv::resize(row, row, cv::Size(), 2, 2, cv::INTER_NEAREST);
  const std::filesystem::path tmp = path.string() + ".tmp.png";
  if (!cv::imwrite(tmp.string(), row)) throw_input_error(path.string(), "cannot be written");
  std::filesystem::rename(tmp, path);
}

}  // namespace fbd::eval
