#pragma once
// Small robust statistics used across stages (timing spreads, range spreads).
#include <vector>

namespace fbd {

double mean(const std::vector<double>& v);
double stddev(const std::vector<double>& v);  // sample standard deviation
// Linear-interpolated percentile, p in [0, 100]. Throws on empty input.
double percentile(std::vector<double> v, double p);
double median(std::vector<double> v);
// Median absolute deviation scaled by 1.4826 (≈ σ for Gaussian data).
double robust_sigma(const std::vector<double>& v);

}  // namespace fbd
