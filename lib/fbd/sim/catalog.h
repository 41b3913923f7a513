#pragma once
// The study's 23 collision objects (six materials) and its two human motions,
// with the physical and visual properties the simulator needs.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/sim/material.h"

namespace fbd::sim {

// Silhouette used by the physics (lowest point) and the renderer. Boxes and
// cylinders move and rotate in the image plane; a cylinder lies with its axis
// along its local x.
enum class Shape { kSphere, kBox, kCylinder };

// Surface pattern drawn in the body frame so that rotation is visible.
enum class Pattern {
  kSeams,       // basketball: dark seam lines
  kCurvedSeam,  // tennis ball: one light curved seam
  kLogo,        // ping-pong ball: a small printed mark
  kHalves,      // two-coloured rubber ball
  kPores,       // foam: speckles
  kWoodGrain,   // bands along the long axis
  kLabel,       // a band of colour across the middle (cans, bottles, cups)
  kMetallic,    // bright specular stripe
  kRing,        // a ring with a hole (key ring)
  kCover,       // notebook / paper box: border and printed block
  kSole,        // shoe: dark sole strip
  kPlain,
};

struct Bgr {
  uint8_t b = 0, g = 0, r = 0;
};

struct ObjectSpec {
  std::string name;
  Material material = Material::kPlastic;
  Shape shape = Shape::kSphere;
  // Extents in metres: sphere (diameter, diameter, diameter); box (x, y, z);
  // cylinder (length along axis, diameter, diameter).
  Eigen::Vector3d size_m{0.1, 0.1, 0.1};
  double mass_kg = 0.1;
  double restitution = 0.5;          // normal speed ratio after/before a bounce
  double friction = 0.4;             // sliding friction coefficient on the floor
  double rolling_resistance = 0.03;  // spheres: deceleration / g while rolling
  double inertia_ratio = 0.4;        // I / (m r^2): 0.4 solid sphere, 0.67 hollow
  bool soft = false;                 // squashes visibly during a contact
  double squash_depth = 0.0;         // peak fractional vertical compression
  double contact_duration_s = 0.0;   // 0 = instantaneous (rigid)
  double spin_min_radps = 0.0;       // initial spin magnitude range
  double spin_max_radps = 0.0;
  Pattern pattern = Pattern::kPlain;
  Bgr base_colour;
  Bgr accent_colour;

  double radius_m() const { return 0.5 * size_m.y(); }
  Eigen::Vector2d half_extents_m() const { return 0.5 * size_m.head<2>(); }
};

enum class MotionKind { kFreeFall, kWalking, kHammer };
std::string to_string(MotionKind kind);

// A human-driven collision: the striking body and what the person holds or wears.
struct HumanMotionSpec {
  std::string name;  // "walking", "hammer"
  MotionKind kind = MotionKind::kWalking;
  ObjectSpec striker;  // shoe or hammer head (its material makes the sound)
  ObjectSpec limb;     // leg or hammer handle, drawn but not the sound source
};

// The 23 objects in a fixed order (index = object id).
const std::vector<ObjectSpec>& object_catalog();
// Throws fbd::Error (input) naming the unknown object and listing the valid names.
const ObjectSpec& find_object(const std::string& name);
std::vector<std::string> object_names();
std::vector<const ObjectSpec*> objects_of(Material material);

const std::vector<HumanMotionSpec>& human_motions();
// Throws fbd::Error (input) for a name other than "walking" or "hammer".
const HumanMotionSpec& find_human_motion(const std::string& name);

}  // namespace fbd::sim
