#pragma once
// A small clean camera and renderer setup shared by the renderer's tests:
// 320×180 pixels, no sensor noise, no shadow, no distractors.
#include "fbd/sim/camera_model.h"
#include "fbd/sim/renderer.h"

namespace fbd::sim::testing {

inline CameraOptions small_camera(double readout_s = 0.0) {
  CameraOptions o;
  o.width_px = 320;
  o.height_px = 180;
  o.hfov_deg = 60.0;
  o.readout_s = readout_s;
  return o;
}

inline RenderConfig clean_config() {
  RenderConfig c;
  c.sensor_noise = false;
  c.cast_shadow = false;
  c.distractors = false;
  return c;
}

}  // namespace fbd::sim::testing
