#pragma once
// The six materials of the study's objects: the manifest's `material` column,
// the store's labels, and what the simulator's physics and sound key on.
#include <array>
#include <string>

namespace fbd {

enum class Material { kWood, kMetal, kFoam, kRubber, kPlastic, kPaper };

inline constexpr std::array<Material, 6> kAllMaterials = {Material::kWood,    Material::kMetal,
                                                          Material::kFoam,    Material::kRubber,
                                                          Material::kPlastic, Material::kPaper};

std::string to_string(Material m);
// Throws fbd::Error (input) naming the unknown material and the valid names.
Material parse_material(const std::string& name);

}  // namespace fbd
