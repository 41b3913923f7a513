#pragma once
// Procedural environments of the study (apartment, basketball court, office
// building, campus pavement, residential area): a textured floor seen in
// perspective, a backdrop (walls, facades, sky), trees, lighting and moving
// distractors. The static part is rendered once per clip.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/sim/camera_model.h"
#include "fbd/sim/catalog.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

enum class Environment {
  kApartment,
  kBasketballCourt,
  kOfficeBuilding,
  kCampusPavement,
  kResidentialArea
};
inline constexpr std::array<Environment, 5> kAllEnvironments = {
    Environment::kApartment, Environment::kBasketballCourt, Environment::kOfficeBuilding,
    Environment::kCampusPavement, Environment::kResidentialArea};
std::string to_string(Environment env);  // "apartment", "basketball_court", ...
// Throws fbd::Error (input) naming the unknown environment and the valid names.
Environment parse_environment(const std::string& name);
bool is_indoor(Environment env);

// Illumination applied as a per-pixel, per-channel gain on everything drawn.
struct Lighting {
  double gain = 1.0;                      // global exposure/brightness factor
  double colour_temperature_k = 5500;     // < 5500 warmer (redder), > 5500 cooler
  double gradient_strength = 0.0;         // ± fraction across the image
  double gradient_angle_rad = 0.0;        // direction of increasing brightness
  double shadow_strength = 0.0;           // darkening at the shadow centre (0..1)
  double shadow_u = 0.5, shadow_v = 0.8;  // shadow centre, fractions of width/height
  double shadow_radius = 0.3;             // fraction of the width
};

// BGR multipliers for a colour temperature (a smooth approximation).
cv::Vec3f colour_temperature_gain(double kelvin);

enum class DistractorKind { kWalker, kCar, kBranch };
std::string to_string(DistractorKind kind);

// Something that moves in the background and is not a sound source.
struct Distractor {
  DistractorKind kind = DistractorKind::kWalker;
  double depth_m = 10.0;
  double x0_m = 0.0;       // position at t = 0 (walker, car); base (branch)
  double speed_mps = 1.3;  // signed, along x; branch: sway frequency in Hz
  double phase_rad = 0.0;
  Bgr colour{60, 60, 60};
};

enum class ClutterKind { kBox, kPole };

// A static thing standing on the floor (boxes, crates, bins, posts, poles),
// drawn into the background; always behind the target.
struct ClutterItem {
  ClutterKind kind = ClutterKind::kBox;
  double x_m = 0.0;       // centre, across
  double depth_m = 5.0;   // z of its front face
  double width_m = 0.5;   // across (a pole's diameter)
  double height_m = 0.5;  // above the floor
  double length_m = 0.5;  // along z (boxes)
  Bgr colour{60, 90, 140};
  Bgr accent{230, 230, 230};  // a tape band (boxes) or stripes (poles)
  int stripes = 0;            // poles: painted bands
};

struct SceneParams {
  Environment environment = Environment::kApartment;
  double ground_y_m = 1.4;         // camera height above the floor
  double backdrop_depth_m = 12.0;  // z of the back wall / facades
  double ceiling_height_m = 2.6;   // indoor only
  Lighting lighting;
  std::vector<Distractor> distractors;
  uint64_t texture_seed = 1;  // varies planks, facades, trees
  // Cluttered scenes: 0 keeps the environment's own texture; 1 adds strong
  // stains, speckles and posters to the floor and walls.
  double texture_contrast = 0.0;
  std::vector<ClutterItem> clutter;
};

// Environment-appropriate random parameters for a target at `target_depth_m`:
// the backdrop lies behind the target and distractors behind it too (so the
// target is never occluded). Distractors appear in about half of the clips when
// allowed.
SceneParams random_scene_params(Environment env, double target_depth_m, double ground_y_m, Rng& rng,
                                bool allow_distractors = true);

// Makes the scene cluttered: strong floor and wall texture and 4–9 boxes and
// poles between the target and the backdrop, spread over the view
// (`tan_half_fov` = half the image width over the focal length). Draws from
// `seed` only, so the rest of the scene stays as it was drawn.
void add_clutter(SceneParams* params, double target_depth_m, double tan_half_fov, uint64_t seed);

// A tree as the renderer draws it: flat shapes at one depth facing the
// camera (world frame: x right, y down, z forward), a trunk and a crown of
// overlapping discs.
struct TreeShape {
  double x_m = 0.0;
  double depth_m = 10.0;
  double trunk_height_m = 3.0;  // from the floor to the crown's centre
  double trunk_width_m = 0.25;
  struct Disc {
    double dx_m = 0, dy_m = 0;  // from the trunk's top
    double radius_m = 1.0;
    float shade = 1.0f;
  };
  std::vector<Disc> crown;
  cv::Vec3f leaf{45, 130, 70};  // BGR albedo
};

// The trees of an outdoor scene (none indoors), spread over this camera's view.
std::vector<TreeShape> scene_trees(const SceneParams& params, const CameraModel& camera);

// Whether the backdrop at `x_m` across and `height_m` above the floor is open
// sky (outdoors, above and between the buildings) rather than a surface.
bool backdrop_is_sky(const SceneParams& params, double x_m, double height_m);

class Scene {
 public:
  // Renders the static background for this camera (once).
  Scene(SceneParams params, const CameraModel& camera);

  const SceneParams& params() const { return params_; }
  // Lit static background, CV_8UC3.
  const cv::Mat& background_bgr() const { return background_bgr_; }
  // Per-pixel BGR illumination gain, CV_32FC3, used for the moving parts.
  const cv::Mat& light_gain() const { return light_gain_; }
  // Extra gain for pixels (e.g. telescope vignetting), applied to both maps.
  void apply_gain(const cv::Mat& gain_32f);

  bool has_distractors() const { return !params_.distractors.empty(); }
  // Draws the distractors at time t onto `frame` (lit). Returns the touched region.
  cv::Rect draw_distractors(cv::Mat& frame, double t_s) const;

 private:
  void render_static();
  void draw_clutter(cv::Mat& albedo) const;

  SceneParams params_;
  CameraModel camera_;
  cv::Mat background_bgr_;
  cv::Mat light_gain_;
  cv::Vec3f mean_gain_{1, 1, 1};
};

}  // namespace fbd::sim
