#pragma once
// Renders video frames of a clip: static scene background, distractors, the
// moving bodies with motion blur and rolling shutter, lighting and sensor noise.
//
// Timing: a frame's timestamp t_k is when row 0 starts exposing. Row r exposes
// over [t_k + readout·r/H, t_k + readout·r/H + exposure]. Rows are rendered in
// bands of `band_rows` that share one time offset.
//
// Handheld shake (shake_px > 0): the steady view is rendered with a margin
// around it, then warped by the camera shake (camera_shake.h) into the output,
// each output row at its own rolling-shutter time, averaged over the exposure
// where the shake moves more than half a pixel in it. The mask takes the same
// warp at mid-exposure (the bodies' coverage, cut at 0.5 as without shake),
// so it and the bbox stay on the object as the frame shows it.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "fbd/sim/camera_model.h"
#include "fbd/sim/camera_shake.h"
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
  double shake_px = 0.0;             // handheld shake amplitude (CameraShake); 0: still
  uint64_t shake_seed = 0;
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

  // The lit static background in output pixels (without shake).
  const cv::Mat& background_bgr() const { return background_view_; }
  const RenderConfig& config() const { return config_; }
  const CameraShake& shake() const { return shake_; }
  // Extra pixels rendered on each side of the view for the shake to reveal.
  int margin_px() const { return margin_px_; }

  struct Primitive;  // one drawable part at one instant (defined in the .cc)

 private:
  void primitives_at(double t_s, std::vector<Primitive>* out) const;
  // The steady view (margin included), without sensor noise.
  void render_steady(double t_s, RenderedFrame* out);
  // Rolling-shutter delay of a row of the steady view at frame time t_s.
  double row_offset_s(double row, double t_s) const;
  void apply_shake(double t_s, RenderedFrame* out);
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
  cv::Mat background_view_;
  // Shake: camera_ and scene_ are the steady view with margin_px_ on each side.
  CameraShake shake_;
  int margin_px_ = 0;
  int out_w_ = 0, out_h_ = 0;
  int shake_samples_ = 1;  // warps averaged over the exposure
  RenderedFrame steady_;
  cv::Mat steady_cover_;   // CV_32FC1: the mask pass's coverage of the sounding bodies
  cv::Mat steady_labels_;  // CV_8UC1: their label wherever they cover any of a pixel
  cv::Mat map_x_, map_y_, warped_, warp_sum_, warped_cover_;
};

}  // namespace fbd::sim
