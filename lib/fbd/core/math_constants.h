#pragma once
// π and the degree, defined once for the whole library (std::numbers is C++20).

namespace fbd {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;

}  // namespace fbd
