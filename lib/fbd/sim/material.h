#pragma once
// The simulator's objects use the workbench's material vocabulary (core).
#include "fbd/core/material.h"

namespace fbd::sim {

using ::fbd::kAllMaterials;
using ::fbd::Material;
using ::fbd::parse_material;
using ::fbd::to_string;

}  // namespace fbd::sim
