#pragma once
// A CLI11 check for counts and seeds that must not be negative. CLI11 reads
// "-1" into an unsigned field as 2^64-1 without a word (fbd-simulate --seed -1
// simulated with seed 18446744073709551615, which a TOML reader cannot read
// back), and its own NonNegativeNumber prints a 300-digit upper bound.
#include <CLI/CLI.hpp>
#include <string>

namespace fbd::tool {

inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const size_t first = value.find_first_not_of(" \t");
        if (first != std::string::npos && value[first] == '-')
          return "must not be negative, got " + value;
        return "";
      },
      "NONNEGATIVE", "non_negative");
}

}  // namespace fbd::tool
