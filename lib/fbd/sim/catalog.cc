#include "fbd/sim/catalog.h"

#include <sstream>

#include "fbd/core/error.h"

namespace fbd::sim {
namespace {

struct Row {
  const char* name;
  Material material;
  Shape shape;
  double sx, sy, sz;  // metres
  double mass_kg;
  double restitution;
  double friction;
  double squash_depth;  // > 0 marks a soft object
  double contact_ms;
  double spin_max_radps;
  Pattern pattern;
  Bgr base, accent;
};

// Sizes and masses are typical retail values; restitution and contact
// durations are plausible for a hard indoor floor (the study reports contacts
// of at most ~16 ms).
const Row kRows[] = {
    // Rubber
    {"basketball",
     Material::kRubber,
     Shape::kSphere,
     0.24,
     0.24,
     0.24,
     0.62,
     0.80,
     0.6,
     0.12,
     9,
     6,
     Pattern::kSeams,
     {30, 90, 215},
     {20, 20, 25}},
    {"tennis_ball",
     Material::kRubber,
     Shape::kSphere,
     0.067,
     0.067,
     0.067,
     0.058,
     0.74,
     0.6,
     0.15,
     5,
     8,
     Pattern::kCurvedSeam,
     {60, 235, 205},
     {235, 245, 245}},
    {"rubber_ball",
     Material::kRubber,
     Shape::kSphere,
     0.15,
     0.15,
     0.15,
     0.25,
     0.78,
     0.7,
     0.10,
     6,
     6,
     Pattern::kHalves,
     {50, 50, 200},
     {200, 120, 30}},
    {"bouncy_ball",
     Material::kRubber,
     Shape::kSphere,
     0.045,
     0.045,
     0.045,
     0.035,
     0.88,
     0.7,
     0.05,
     2,
     10,
     Pattern::kHalves,
     {200, 60, 140},
     {40, 220, 240}},
    // Plastic
    {"ping_pong_ball",
     Material::kPlastic,
     Shape::kSphere,
     0.04,
     0.04,
     0.04,
     0.0027,
     0.88,
     0.3,
     0,
     0,
     12,
     Pattern::kLogo,
     {235, 240, 245},
     {40, 40, 200}},
    {"plastic_bottle",
     Material::kPlastic,
     Shape::kCylinder,
     0.22,
     0.07,
     0.07,
     0.06,
     0.38,
     0.35,
     0,
     0,
     10,
     Pattern::kLabel,
     {215, 200, 170},
     {40, 60, 200}},
    {"plastic_cup",
     Material::kPlastic,
     Shape::kCylinder,
     0.10,
     0.08,
     0.08,
     0.012,
     0.30,
     0.35,
     0,
     0,
     10,
     Pattern::kLabel,
     {60, 60, 210},
     {230, 230, 230}},
    {"plastic_box",
     Material::kPlastic,
     Shape::kBox,
     0.20,
     0.10,
     0.15,
     0.20,
     0.32,
     0.35,
     0,
     0,
     5,
     Pattern::kPlain,
     {190, 140, 60},
     {230, 200, 150}},
    {"plastic_toy_block",
     Material::kPlastic,
     Shape::kBox,
     0.064,
     0.038,
     0.032,
     0.012,
     0.45,
     0.35,
     0,
     0,
     8,
     Pattern::kLogo,
     {40, 180, 60},
     {230, 230, 230}},
    // Wood
    {"wooden_block",
     Material::kWood,
     Shape::kBox,
     0.08,
     0.08,
     0.08,
     0.28,
     0.42,
     0.45,
     0,
     0,
     3,
     Pattern::kWoodGrain,
     {90, 160, 210},
     {50, 100, 150}},
    {"wooden_brick",
     Material::kWood,
     Shape::kBox,
     0.20,
     0.05,
     0.10,
     0.55,
     0.40,
     0.45,
     0,
     0,
     2,
     Pattern::kWoodGrain,
     {70, 130, 185},
     {40, 80, 125}},
    {"wooden_spoon",
     Material::kWood,
     Shape::kBox,
     0.30,
     0.02,
     0.05,
     0.05,
     0.45,
     0.45,
     0,
     0,
     4,
     Pattern::kWoodGrain,
     {110, 175, 220},
     {70, 120, 165}},
    {"cutting_board",
     Material::kWood,
     Shape::kBox,
     0.30,
     0.02,
     0.20,
     0.60,
     0.35,
     0.45,
     0,
     0,
     2,
     Pattern::kWoodGrain,
     {100, 160, 200},
     {60, 105, 150}},
    // Metal
    {"metal_can",
     Material::kMetal,
     Shape::kCylinder,
     0.12,
     0.066,
     0.066,
     0.35,
     0.30,
     0.3,
     0,
     0,
     15,
     Pattern::kLabel,
     {190, 190, 195},
     {40, 40, 190}},
    {"metal_key_ring",
     Material::kMetal,
     Shape::kSphere,
     0.06,
     0.06,
     0.06,
     0.05,
     0.20,
     0.4,
     0,
     0,
     20,
     Pattern::kRing,
     {170, 175, 180},
     {230, 235, 240}},
    {"steel_bottle",
     Material::kMetal,
     Shape::kCylinder,
     0.25,
     0.07,
     0.07,
     0.40,
     0.30,
     0.3,
     0,
     0,
     12,
     Pattern::kMetallic,
     {160, 165, 170},
     {245, 245, 250}},
    {"metal_spanner",
     Material::kMetal,
     Shape::kBox,
     0.20,
     0.012,
     0.03,
     0.20,
     0.35,
     0.3,
     0,
     0,
     15,
     Pattern::kMetallic,
     {120, 125, 130},
     {220, 225, 230}},
    // Foam
    {"foam_ball",
     Material::kFoam,
     Shape::kSphere,
     0.10,
     0.10,
     0.10,
     0.02,
     0.45,
     0.8,
     0.30,
     12,
     5,
     Pattern::kPores,
     {40, 200, 240},
     {20, 150, 200}},
    {"foam_block",
     Material::kFoam,
     Shape::kBox,
     0.15,
     0.10,
     0.10,
     0.03,
     0.22,
     0.8,
     0.30,
     15,
     3,
     Pattern::kPores,
     {200, 170, 80},
     {160, 130, 50}},
    {"foam_roller",
     Material::kFoam,
     Shape::kCylinder,
     0.30,
     0.10,
     0.10,
     0.15,
     0.30,
     0.8,
     0.25,
     14,
     3,
     Pattern::kPores,
     {90, 60, 40},
     {140, 110, 80}},
    // Paper
    {"paper_box",
     Material::kPaper,
     Shape::kBox,
     0.20,
     0.12,
     0.15,
     0.15,
     0.15,
     0.5,
     0,
     0,
     3,
     Pattern::kCover,
     {110, 160, 190},
     {60, 90, 120}},
    {"notebook",
     Material::kPaper,
     Shape::kBox,
     0.21,
     0.015,
     0.297,
     0.30,
     0.10,
     0.5,
     0,
     0,
     3,
     Pattern::kCover,
     {140, 60, 30},
     {235, 235, 235}},
    {"paper_cup",
     Material::kPaper,
     Shape::kCylinder,
     0.09,
     0.08,
     0.08,
     0.01,
     0.20,
     0.5,
     0,
     0,
     8,
     Pattern::kLabel,
     {235, 235, 240},
     {60, 140, 60}},
};

ObjectSpec from_row(const Row& row) {
  ObjectSpec s;
  s.name = row.name;
  s.material = row.material;
  s.shape = row.shape;
  s.size_m = {row.sx, row.sy, row.sz};
  s.mass_kg = row.mass_kg;
  s.restitution = row.restitution;
  s.friction = row.friction;
  s.soft = row.squash_depth > 0;
  s.squash_depth = row.squash_depth;
  s.contact_duration_s = row.contact_ms * 1e-3;
  s.spin_min_radps = 0.0;
  s.spin_max_radps = row.spin_max_radps;
  s.pattern = row.pattern;
  s.base_colour = row.base;
  s.accent_colour = row.accent;
  // Thin-walled balls are hollow; a foam ball is close to solid.
  const std::string name = row.name;
  s.inertia_ratio =
      (name == "basketball" || name == "ping_pong_ball" || name == "tennis_ball") ? 2.0 / 3.0 : 0.4;
  s.rolling_resistance = row.material == Material::kFoam ? 0.08 : 0.03;
  return s;
}

std::string joined_names(const std::vector<std::string>& names) {
  std::ostringstream out;
  for (size_t i = 0; i < names.size(); ++i) out << (i ? ", " : "") << names[i];
  return out.str();
}

}  // namespace

std::string to_string(MotionKind kind) {
  switch (kind) {
    case MotionKind::kFreeFall:
      return "free_fall";
    case MotionKind::kWalking:
      return "walking";
    case MotionKind::kHammer:
      return "hammer";
  }
  return "unknown";
}

const std::vector<ObjectSpec>& object_catalog() {
  static const std::vector<ObjectSpec> catalog = [] {
    std::vector<ObjectSpec> out;
    for (const Row& row : kRows) out.push_back(from_row(row));
    return out;
  }();
  return catalog;
}

std::vector<std::string> object_names() {
  std::vector<std::string> names;
  for (const ObjectSpec& s : object_catalog()) names.push_back(s.name);
  return names;
}

const ObjectSpec& find_object(const std::string& name) {
  for (const ObjectSpec& s : object_catalog())
    if (s.name == name) return s;
  throw_input_error(name, "unknown object (valid: " + joined_names(object_names()) + ")", "object");
}

std::vector<const ObjectSpec*> objects_of(Material material) {
  std::vector<const ObjectSpec*> out;
  for (const ObjectSpec& s : object_catalog())
    if (s.material == material) out.push_back(&s);
  return out;
}

const std::vector<HumanMotionSpec>& human_motions() {
  static const std::vector<HumanMotionSpec> motions = [] {
    HumanMotionSpec walking;
    walking.name = "walking";
    walking.kind = MotionKind::kWalking;
    ObjectSpec& shoe = walking.striker;
    shoe.name = "shoe";
    shoe.material = Material::kRubber;  // the sole meets the floor
    shoe.shape = Shape::kBox;
    shoe.size_m = {0.28, 0.09, 0.10};
    shoe.mass_kg = 0.4;
    shoe.restitution = 0.0;
    shoe.pattern = Pattern::kSole;
    shoe.base_colour = {200, 200, 205};
    shoe.accent_colour = {40, 40, 45};
    ObjectSpec& leg = walking.limb;
    leg.name = "leg";
    leg.material = Material::kPaper;  // cloth; never a sound source
    leg.shape = Shape::kCylinder;
    leg.size_m = {0.9, 0.13, 0.13};
    leg.pattern = Pattern::kPlain;
    leg.base_colour = {110, 70, 40};

    HumanMotionSpec hammer;
    hammer.name = "hammer";
    hammer.kind = MotionKind::kHammer;
    ObjectSpec& head = hammer.striker;
    head.name = "hammer_head";
    head.material = Material::kMetal;
    head.shape = Shape::kBox;
    head.size_m = {0.035, 0.11, 0.03};  // x along the handle, y across it
    head.mass_kg = 0.45;
    head.restitution = 0.15;
    head.pattern = Pattern::kMetallic;
    head.base_colour = {90, 92, 95};
    head.accent_colour = {210, 212, 215};
    ObjectSpec& handle = hammer.limb;
    handle.name = "hammer_handle";
    handle.material = Material::kWood;
    handle.shape = Shape::kCylinder;
    handle.size_m = {0.30, 0.03, 0.03};
    handle.pattern = Pattern::kWoodGrain;
    handle.base_colour = {80, 140, 190};
    handle.accent_colour = {50, 90, 130};
    return std::vector<HumanMotionSpec>{walking, hammer};
  }();
  return motions;
}

const HumanMotionSpec& find_human_motion(const std::string& name) {
  for (const HumanMotionSpec& m : human_motions())
    if (m.name == name) return m;
  throw_input_error(name, "unknown human motion (valid: walking, hammer)", "motion");
}

}  // namespace fbd::sim
