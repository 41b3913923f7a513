#include "fbd/io/rig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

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

// Seen reviewing the rig reader while writing tests/fuzz/fuzz_rig.cc: TOML's
// nan passed the positive-focal-length check and inf any sign check, and a
// NaN focal length turns every depth map built with the rig into NaN.
TEST(Rig, NumbersThatAreNotFiniteAreInputErrors) {
  fbd::testing::TempDir dir;
  const std::string camera =
      "[[camera]]\nname = \"main\"\nwidth = 1920\nheight = 1080\n"
      "fx_px = 1500.0\nfy_px = 1500.0\ncx_px = 960.0\ncy_px = 540.0\n";
  struct Case {
    std::string name, text, reason;
  };
  const std::vector<Case> cases = {
      {"fx.toml", std::string(camera).replace(camera.find("fx_px = 1500.0"), 14, "fx_px = nan"),
       "camera 'main': fx_px must be a finite number"},
      {"cx.toml", std::string(camera).replace(camera.find("cx_px = 960.0"), 13, "cx_px = -inf"),
       "camera 'main': cx_px must be a finite number"},
      {"temperature.toml", "temperature_c = nan\n" + camera,
       "temperature_c must be a finite number"},
      {"offset.toml", "av_offset_s = inf\n" + camera, "av_offset_s must be a finite number"},
      {"translation.toml", camera + "[lidar]\ntranslation_m = [0.0, nan, 0.0]\n",
       "lidar.translation_m must be a finite number"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir / c.name) << c.text;
    try {
      read_rig(dir / c.name);
      ADD_FAILURE() << "no error for " << c.name;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(c.name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.reason), std::string::npos) << e.what();
    }
  }
}

// Found by fuzz_config through the experiment reader, and the same in every
// TOML reader: toml11 3.7.1 reports a bad UTF-8 byte inside a '...' string by
// stepping past the end of its buffer (ASan: heap-buffer-overflow in
// location::reset). The text is checked before toml11 sees it; under
// scripts/test.sh --sanitize this input overflowed before the check.
TEST(Rig, TextThatIsNotUtf8IsAnInputError) {
  fbd::testing::TempDir dir;
  std::ofstream(dir / "latin1.toml")
      << "default_camera = 'caméra'\n[clip_camera]\n'\xDB\xDB' = 'x'\n";
  try {
    read_rig(dir / "latin1.toml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("latin1.toml: not UTF-8 text (byte 42)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fbd::io
