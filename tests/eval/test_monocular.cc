// The monocular evaluation's pieces on maps whose answers are known: the
// object's mask placed in the whole frame, depth (camera z) to range, and
// the alignment of relative and inverse networks to the LiDAR map.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "../support/temp_dir.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/eval/monocular_eval.h"
#include "fbd/eval/scene_depth_eval.h"
#include "fbd/io/h5_store.h"

namespace fbd::eval {
namespace {

namespace schema = dataset::schema;

// A network that answers with a function of the pixel.
class FakeNet : public infer::MonocularDepth {
 public:
  FakeNet(vision::MonocularOutput output, std::function<float(int, int)> value)
      : output_(output), value_(std::move(value)) {}
  cv::Mat predict(const cv::Mat& rgb) const override {
    cv::Mat out(rgb.size(), CV_32FC1);
    for (int y = 0; y < out.rows; ++y)
      for (int x = 0; x < out.cols; ++x) out.at<float>(y, x) = value_(x, y);
    return out;
  }
  vision::MonocularOutput output() const override { return output_; }
  const std::filesystem::path& path() const override { return path_; }
  int frame_width_px() const override { return 0; }

 private:
  vision::MonocularOutput output_;
  std::function<float(int, int)> value_;
  std::filesystem::path path_ = "fake.pt";
};

// A 64 x 36 frame of a 640 x 360 recording: a slanted scene whose depth grows
// to the right, an object's 20 x 20 crop at source (300, 100) holding a
// 10 x 10 square.
float scene_depth_m(int x, int y) {
  return 5.0f + 0.5f * x + 0.1f * y;
}

std::filesystem::path write_sequence(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "store.h5";
  io::H5Store s = io::H5Store::create(file);
  const std::string g = schema::sequence("seq");
  s.create_group(g);
  std::vector<uint8_t> rgb(64 * 36 * 3, 128);
  std::vector<float> depth(64 * 36, 0.0f);
  for (int y = 0; y < 36; ++y)
    for (int x = 0; x < 64; ++x)
      if ((x + y) % 2 == 0) depth[y * 64 + x] = scene_depth_m(x, y);
  s.write(g + "/" + schema::kFrameFull, rgb, {36, 64, 3});
  s.write(g + "/" + schema::kDepthMap, depth, {36, 64});
  std::vector<uint8_t> masks(2 * 20 * 20, 0);
  for (int y = 5; y < 15; ++y)
    for (int x = 5; x < 15; ++x) masks[400 + y * 20 + x] = 1;  // frame 1 only
  s.write(g + "/" + schema::kMaskCrop, masks, {2, 20, 20});
  s.set_attr(g, "crop_box", std::string("300,100,20,20"));
  s.set_attr(g, schema::kFrameFullIndexAttr, int64_t{1});
  s.set_attr(g, "source_width", int64_t{640});
  s.set_attr(g, "source_height", int64_t{360});
  s.commit();
  return file;
}

io::CameraIntrinsics camera() {
  io::CameraIntrinsics c;
  c.width = 640, c.height = 360;
  c.fx_px = c.fy_px = 500;
  c.cx_px = 320, c.cy_px = 180;
  return c;
}

TEST(MonocularFrame, TheCropMaskLandsWhereTheCropBoxSays) {
  testing::TempDir tmp;
  const io::H5Store store = io::H5Store::open_read(write_sequence(tmp.path()));
  std::string why;
  const auto f = read_monocular_frame(store, "seq", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->rgb.size(), cv::Size(64, 36));
  // Source (305..314, 105..114) at a tenth: the frame's pixel (30..31, 10..11).
  EXPECT_EQ(cv::countNonZero(f->object_mask), 1);
  EXPECT_EQ(f->object_mask.at<uint8_t>(11, 31), 1);
  EXPECT_FALSE(read_monocular_frame(store, "none", &why));
  EXPECT_FALSE(why.empty());
}

TEST(MonocularFrame, RangeIsDepthAlongEachPixelsRay) {
  const cv::Mat z(36, 64, CV_32FC1, cv::Scalar(10.0f));
  const cv::Mat r = range_from_depth(z, camera(), 640, 360);
  // Pixel (0, 0) is source (4.5, 4.5): its ray leaves the axis by
  // (315.5 / 500, 175.5 / 500).
  const double a = (4.5 - 320) / 500, b = (4.5 - 180) / 500;
  EXPECT_NEAR(r.at<float>(0, 0), 10 * std::sqrt(1 + a * a + b * b), 1e-4);
  EXPECT_NEAR(r.at<float>(18, 32), 10 * std::sqrt(1 + std::pow(4.5 / 500, 2) * 2), 1e-4);
}

TEST(MonocularEstimate, MetricRelativeAndInverseNetworksAgreeOnceAligned) {
  testing::TempDir tmp;
  const io::H5Store store = io::H5Store::open_read(write_sequence(tmp.path()));
  std::string why;
  auto f = read_monocular_frame(store, "seq", &why);
  ASSERT_TRUE(f);
  // A bigger object for the median: the frame's (28..33, 8..13).
  f->object_mask(cv::Rect(28, 8, 6, 6)).setTo(1);
  const FakeNet metric(vision::MonocularOutput::kMetricDepth, scene_depth_m);
  const FakeNet relative(vision::MonocularOutput::kRelativeDepth,
                         [](int x, int y) { return 0.25f * scene_depth_m(x, y); });
  const FakeNet inverse(vision::MonocularOutput::kInverseDepth,
                        [](int x, int y) { return 3.0f / scene_depth_m(x, y) + 0.2f; });
  const cv::Mat range = range_from_depth(
      [] {
        cv::Mat d(36, 64, CV_32FC1);
        for (int y = 0; y < 36; ++y)
          for (int x = 0; x < 64; ++x) d.at<float>(y, x) = scene_depth_m(x, y);
        return d;
      }(),
      camera(), 640, 360);
  const double expected = vision::median_in_mask(range, f->object_mask);
  for (const FakeNet* net : {&metric, &relative, &inverse}) {
    const MonocularEstimate e = estimate_monocular(*net, *f, camera());
    ASSERT_TRUE(e.range_m) << e.reason;
    EXPECT_NEAR(*e.range_m, expected, 2e-3 * expected) << e.alignment;
    ASSERT_TRUE(e.map);
    EXPECT_LT(e.map->abs_rel, 2e-3) << e.alignment;
    EXPECT_NEAR(e.map->delta1, 1.0, 1e-9);
  }
  EXPECT_EQ(estimate_monocular(metric, *f, camera()).alignment, "none");
  EXPECT_NE(estimate_monocular(relative, *f, camera()).alignment, "none");
  // A relative network without a scan cannot be aligned; a metric one can
  // still say the object's range.
  f->depth_map_m.release();
  EXPECT_FALSE(estimate_monocular(relative, *f, camera()).range_m);
  EXPECT_TRUE(estimate_monocular(metric, *f, camera()).range_m);
  // No mask, no range, and the reason says so.
  f->object_mask.setTo(0);
  const MonocularEstimate none = estimate_monocular(metric, *f, camera());
  EXPECT_FALSE(none.range_m);
  EXPECT_NE(none.reason.find("mask"), std::string::npos);
}

TEST(SceneDepth, TwoImpactsOfOneRecordingFixAnInverseNetworksScaleAndShift) {
  testing::TempDir tmp;
  const io::H5Store store = io::H5Store::open_read(write_sequence(tmp.path()));
  std::string why;
  const auto f = read_monocular_frame(store, "seq", &why);
  ASSERT_TRUE(f);
  auto inverse = [](int x, int y) { return 3.0f / scene_depth_m(x, y) + 0.2f; };
  // Two impacts of one recording, at two places of the scene.
  std::vector<SceneFrame> frames;
  std::map<std::string, double> anchor_range;
  const cv::Rect objects[] = {cv::Rect(8, 20, 4, 4), cv::Rect(50, 6, 4, 4)};
  for (int k = 0; k < 2; ++k) {
    SceneFrame s;
    s.sequence = "seq" + std::to_string(k);
    s.clip_id = "clip";
    s.distance_m = 12;
    s.frame = *f;
    // A buffer of its own (assigning zeros() would write into the shared one).
    s.frame.object_mask = cv::Mat(f->rgb.size(), CV_8UC1, cv::Scalar(0));
    s.frame.object_mask(objects[k]).setTo(1);
    s.network = cv::Mat(f->rgb.size(), CV_32FC1);
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 64; ++x) s.network.at<float>(y, x) = inverse(x, y);
    s.output = vision::MonocularOutput::kInverseDepth;
    s.camera = camera();
    // The anchor says the object's true range.
    cv::Mat z(36, 64, CV_32FC1);
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 64; ++x) z.at<float>(y, x) = scene_depth_m(x, y);
    anchor_range[s.sequence] =
        vision::median_in_mask(range_from_depth(z, camera(), 640, 360), s.frame.object_mask);
    frames.push_back(s);
  }
  const SceneDepthResult r = evaluate_scene_depth("net", "physics", frames, anchor_range);
  EXPECT_EQ(r.frames, 2);
  EXPECT_EQ(r.anchored, 2);
  EXPECT_TRUE(r.failures.empty());
  int anchored = 0;
  for (const MapRow& row : r.rows) {
    EXPECT_NE(row.method, "net") << "an inverse network has no metric map as it is";
    if (row.method != "net anchored (physics)") continue;
    ++anchored;
    EXPECT_LT(row.metrics.abs_rel, 0.03) << row.alignment;
    EXPECT_NE(row.alignment.find("scale and shift"), std::string::npos);
  }
  EXPECT_EQ(anchored, 2);
  // Read on the surface under each object instead: the same scene, the same fit.
  for (const MapRow& row :
       evaluate_scene_depth("net", "physics", frames, anchor_range, AnchorRegion::kBelow).rows)
    if (row.method == "net anchored (physics)") {
      EXPECT_LT(row.metrics.abs_rel, 0.05);
    }
  // Without anchors the recording is named with the reason.
  const SceneDepthResult none = evaluate_scene_depth("net", "physics", frames, {});
  ASSERT_EQ(none.failures.size(), 1u);
  EXPECT_NE(none.failures[0].find("clip"), std::string::npos);

  // The same impacts as two recordings: each alone has one anchor, which
  // fixes a scale but not the shift; naming their one scene pools them.
  frames[0].clip_id = "a";
  frames[1].clip_id = "b";
  auto worst_anchored = [&](const SceneDepthResult& result, std::string* alignment) {
    double worst = 0;
    for (const MapRow& row : result.rows)
      if (row.method == "net anchored (physics)") {
        worst = std::max(worst, row.metrics.abs_rel);
        *alignment = row.alignment;
      }
    return worst;
  };
  std::string alignment;
  EXPECT_GT(worst_anchored(evaluate_scene_depth("net", "physics", frames, anchor_range), &alignment),
            0.1);
  EXPECT_EQ(alignment.find("shift"), std::string::npos) << alignment;
  frames[0].scene = frames[1].scene = "court";
  EXPECT_LT(worst_anchored(evaluate_scene_depth("net", "physics", frames, anchor_range), &alignment),
            0.03);
  EXPECT_NE(alignment.find("2 impact(s) of the scene, scale and shift"), std::string::npos)
      << alignment;
}

}  // namespace
}  // namespace fbd::eval
