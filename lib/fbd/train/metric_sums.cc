#include "fbd/train/metric_sums.h"

#include <limits>

namespace fbd::train {

double MetricSums::ratio(const std::string& numerator, const std::string& denominator) const {
  const double d = get(denominator);
  return d > 0 ? get(numerator) / d : std::numeric_limits<double>::quiet_NaN();
}

void MetricSums::merge(const MetricSums& other) {
  for (const auto& [k, v] : other.sums) sums[k] += v;
  for (const auto& [k, v] : other.values) values[k].insert(values[k].end(), v.begin(), v.end());
}

}  // namespace fbd::train
