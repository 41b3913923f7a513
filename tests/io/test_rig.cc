#include "fbd/io/rig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"

namespace fbd::io {
namespace {

TEST(Rig, RoundTripsCamerasExtrinsicAndClipMapping) {
  fbd::testing::TempDir dir;
  Rig rig;
  rig.temperature_c = 12.5;
  rig.cameras.push_back(default_intrinsics(1280, 720, 67.0, 1.0));
  rig.cameras.push_back(default_intrinsics(1280, 720, 67.0, 5.0));
  rig.cameras[1].rolling_shutter_readout_s = 0.0081;
  rig.cameras[1].exposure_s = 0.0005;
  rig.default_camera = rig.cameras[0].name;
  rig.clip_camera["far_clip"] = rig.cameras[1].name;
  rig.lidar_to_camera_translation_m = {0.01, -0.1, 0.05};
  write_rig(dir / "rig.toml", rig);
  const Rig back = read_rig(dir / "rig.toml");
  EXPECT_DOUBLE_EQ(back.temperature_c, 12.5);
  ASSERT_EQ(back.cameras.size(), 2u);
  EXPECT_NEAR(back.camera_for("far_clip").fx_px, 5.0 * back.camera_for("near_clip").fx_px, 1e-6);
  EXPECT_EQ(back.camera_for("near_clip").width, 1280);
  EXPECT_DOUBLE_EQ(back.camera_for("far_clip").rolling_shutter_readout_s, 0.0081);
  EXPECT_DOUBLE_EQ(back.camera_for("far_clip").exposure_s, 0.0005);
  EXPECT_DOUBLE_EQ(back.camera_for("near_clip").exposure_s, 0.0);
  EXPECT_DOUBLE_EQ(back.lidar_to_camera_rotation[2][0], 1.0);
  EXPECT_DOUBLE_EQ(back.lidar_to_camera_translation_m[1], -0.1);
  // A 67° phone camera at 1280 px: f = 640 / tan(33.5°).
  EXPECT_NEAR(rig.cameras[0].fx_px, 640.0 / std::tan(33.5 * M_PI / 180.0), 1e-9);
}

TEST(Rig, HandWrittenMinimalRigAndErrors) {
  fbd::testing::TempDir dir;
  std::ofstream(dir / "rig.toml") << "[[camera]]\nname = \"main\"\nwidth = 1920\nheight = 1080\n"
                                     "fx_px = 1500.0\nfy_px = 1500.0\ncx_px = 960.0\ncy_px = 540.0\n";
  const Rig rig = read_rig(dir / "rig.toml");
  EXPECT_EQ(rig.default_camera, "main");
  EXPECT_EQ(rig.camera_for("anything").height, 1080);
  EXPECT_EQ(rig.camera_for("anything").exposure_s, 0.0);  // optional: unknown
  std::ofstream(dir / "negative.toml")
      << "[[camera]]\nname = \"main\"\nwidth = 1920\nheight = 1080\nfx_px = 1500.0\n"
         "fy_px = 1500.0\ncx_px = 960.0\ncy_px = 540.0\nexposure_s = -0.001\n";
  EXPECT_THROW(read_rig(dir / "negative.toml"), Error);
  std::ofstream(dir / "bad.toml") << "[[camera]]\nname = \"main\"\nwidth = 1920\n";
  try {
    read_rig(dir / "bad.toml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "syntax.toml") << "width = = 3\n";
  EXPECT_THROW(read_rig(dir / "syntax.toml"), Error);
  EXPECT_THROW(read_rig(dir / "missing.toml"), Error);
}

}  // namespace
}  // namespace fbd::io
