#include "fbd/sim/material.h"

#include "fbd/core/error.h"

namespace fbd::sim {

std::string to_string(Material m) {
  switch (m) {
    case Material::kWood: return "wood";
    case Material::kMetal: return "metal";
    case Material::kFoam: return "foam";
    case Material::kRubber: return "rubber";
    case Material::kPlastic: return "plastic";
    case Material::kPaper: return "paper";
  }
  return "unknown";
}

Material parse_material(const std::string& name) {
  for (Material m : kAllMaterials)
    if (to_string(m) == name) return m;
  throw_input_error(name, "unknown material (valid: wood, metal, foam, rubber, plastic, paper)",
                    "material");
}

}  // namespace fbd::sim
