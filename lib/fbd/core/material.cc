#include "fbd/core/material.h"

#include "fbd/core/enum_names.h"

namespace fbd {
namespace {

constexpr EnumNames<Material, 6> kMaterialNames = {{{Material::kWood, "wood"},
                                                    {Material::kMetal, "metal"},
                                                    {Material::kFoam, "foam"},
                                                    {Material::kRubber, "rubber"},
                                                    {Material::kPlastic, "plastic"},
                                                    {Material::kPaper, "paper"}}};

}  // namespace

std::string to_string(Material m) {
  return enum_name(kMaterialNames, m);
}

Material parse_material(const std::string& name) {
  return parse_enum(kMaterialNames, name, "material", "material");
}

}  // namespace fbd
