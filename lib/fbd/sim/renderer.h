#pragma once
// Renders video frames of a clip: static scene background, distractors, the
// moving bodies with motion blur and rolling shutter, lighting and sensor noise.
//
// Timing: a frame's timestamp t_k is when row 0 starts exposing. Row r exposes
// over [t_k + readout·r/H, t_k + readout·r/H + exposure]. Rows are rendered in
// bands of `band_rows` that share one time offset.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "fbd/sim/camera_model.h"
#include "fbd/sim/rng.h"
#include "fbd/sim/scene.h"
#include "fbd/sim/trajectory.h"

namespace fbd::sim {

struct RenderConfig {
  bool motion_blur = true;
  double exposure_s = 0.002;    // shutter open time per row
  int exposure_samples = 5;     // sub-frame samples averaged over the exposure
  bool rolling_shutter = true;  // uses the camera's readout_s; off = global shutter
  int band_rows = 4;            // rows sharing one rolling-shutter time
  bool sensor_noise = true;
  double read_noise_dn = 1.5;       // signal-independent noise std, in 8-bit levels
  double shot_noise_dn = 0.06;      // shot-noise variance per level of signal
  bool noise_follows_light = true;  // dimmer scene → higher ISO → more noise
  bool distractors = true;
  bool cast_shadow = true;           // soft shadow under the bodies
  double telescope_vignette = 0.35;  // edge darkening when zoom > 1
  double telescope_blur_px = 0.6;    // optical blur sigma when zoom > 1
};

struct RenderedFrame {
  double t_s = 0.0;
  cv::Mat bgr;    // CV_8UC3
  cv::Mat mask;   // CV_8UC1: body index + 1 where a sound-making body is, each row at its mid-exposure
  cv::Rect bbox;  // of the mask; empty when the body is not in view
  bool target_visible = false;
};

class VideoRenderer {
 public:
  // Copies what it needs from the scene; `rng` seeds the sensor noise.
  // Throws fbd::Error (input) for an invalid config.
  VideoRenderer(const Scene& scene, const CameraModel& camera, Trajectory trajectory,
                const RenderConfig& config, Rng rng);

  RenderedFrame render(double t_s);
  // Same, reusing `out`'s buffers.
  void render_into(double t_s, RenderedFrame* out);

  const cv::Mat& background_bgr() const { return scene_.background_bgr(); }
  const RenderConfig& config() const { return config_; }

  struct Primitive;  // one drawable part at one instant (defined in the .cc)

 private:
  void primitives_at(double t_s, std::vector<Primitive>* out) const;
  void add_noise(cv::Mat& bgr, double t_s) const;

  Scene scene_;
  CameraModel camera_;
  Trajectory trajectory_;
  RenderConfig config_;
  uint64_t noise_seed_ = 0;
  std::vector<float> noise_table_;
  float noise_sigma_[256] = {};
  cv::Mat blurred_background_;  // telescope: background softened once
  cv::Mat acc_colour_;          // CV_32FC3, premultiplied sum over samples
  cv::Mat acc_alpha_;           // CV_32FC1
};

}  // namespace fbd::sim
