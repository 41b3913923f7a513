#include "fbd/core/acoustics.h"

#include <cmath>

#include "fbd/core/error.h"

namespace fbd {

double speed_of_sound_mps(double temperature_c) {
  if (temperature_c <= -273.15)
    throw_input_error("speed_of_sound", "temperature below absolute zero", "temperature_c");
  return 331.3 * std::sqrt(1.0 + temperature_c / 273.15);
}

}  // namespace fbd
