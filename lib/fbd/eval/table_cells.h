#pragma once
// Cells of the Markdown tables: a dash where there is no value.
#include <cmath>
#include <optional>
#include <string>

#include "fbd/core/strprintf.h"

namespace fbd::eval {

inline const char* const kDash = "\u2014";

// A fraction as a percentage with one decimal, "4.7 %".
inline std::string percent(const std::optional<double>& fraction) {
  if (!fraction || std::isnan(*fraction)) return kDash;
  return strprintf("%.1f %%", 100 * *fraction);
}

}  // namespace fbd::eval
