#pragma once
// Air as the medium between a collision and the microphone. Every stage that
// turns a delay into a distance (the builder, evaluation, measuring) and the
// simulator that makes the delay use this one formula.

namespace fbd {

// Speed of sound in dry air, 331.3 · sqrt(1 + T / 273.15) m/s. Throws
// fbd::Error (input) for a temperature at or below absolute zero.
double speed_of_sound_mps(double temperature_c);

}  // namespace fbd
