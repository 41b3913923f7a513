#pragma once
// One table of names per enum serves both directions: to_string for files
// and logs, and parsing of options with an error that lists the valid names.
#include <array>
#include <string>
#include <utility>

#include "fbd/core/error.h"

namespace fbd {

template <typename E, size_t N>
using EnumNames = std::array<std::pair<E, const char*>, N>;

template <typename E, size_t N>
std::string enum_name(const EnumNames<E, N>& names, E value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return names[0].second;
}

// Throws fbd::Error (input) naming `name`, what it should be and the valid names.
template <typename E, size_t N>
E parse_enum(const EnumNames<E, N>& names, const std::string& name, const std::string& what,
             const std::string& field) {
  std::string valid;
  for (const auto& [v, n] : names) {
    if (name == n) return v;
    valid += (valid.empty() ? "" : ", ") + std::string(n);
  }
  throw_input_error(name, "unknown " + what + " (valid: " + valid + ")", field);
}

}  // namespace fbd
