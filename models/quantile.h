// The one quantile of a sample that every figure of murk uses (medians of
// seeds, p99 of timings, the fidelity statistics): linear between order
// statistics, numpy's default (Hyndman and Fan's type 7).  For the sorted
// x_0 ≤ … ≤ x_{n−1} and r = p·(n − 1):
//   Q(p) = x_⌊r⌋ + (r − ⌊r⌋)·(x_⌊r⌋+1 − x_⌊r⌋),
// so the median of an even count is the mean of the middle two.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace murk {

/// Q(p) of `values` for p in [0, 1]; 0 for no values.
inline double Quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double r = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const std::size_t i = static_cast<std::size_t>(r);
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (r - static_cast<double>(i)) * (values[i + 1] - values[i]);
}

}  // namespace murk
