#pragma once
// What a task accumulates over an epoch: named sums (a metric's numerator
// and denominator) and, for medians, named lists of per-row values.
#include <map>
#include <string>
#include <vector>

namespace fbd::train {

struct MetricSums {
  std::map<std::string, double> sums;
  std::map<std::string, std::vector<double>> values;

  void add(const std::string& name, double value) { sums[name] += value; }
  double get(const std::string& name) const {
    const auto it = sums.find(name);
    return it == sums.end() ? 0.0 : it->second;
  }
  // numerator / denominator, NaN when the denominator is 0 (no such rows).
  double ratio(const std::string& numerator, const std::string& denominator) const;
  void merge(const MetricSums& other);
};

}  // namespace fbd::train
