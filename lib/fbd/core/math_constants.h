#pragma once
// π, the degree and NaN, defined once for the whole library (std::numbers is C++20).
#include <limits>

namespace fbd {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace fbd
