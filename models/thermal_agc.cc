#include "models/thermal_agc.h"

#include <algorithm>
#include <cmath>

namespace murk {

void PlateauEqualise(const std::uint16_t* counts, std::size_t n, std::uint8_t* out, double plateau) {
  if (n == 0) return;
  std::vector<std::uint32_t> hist(65536, 0);
  std::uint16_t lo = counts[0], hi = counts[0];
  for (std::size_t i = 0; i < n; ++i) {
    ++hist[counts[i]];
    lo = std::min(lo, counts[i]);
    hi = std::max(hi, counts[i]);
  }
  const double cap = plateau * static_cast<double>(n);
  double total = 0.0;
  for (int c = lo; c <= hi; ++c) total += std::min<double>(hist[static_cast<std::size_t>(c)], cap);
  // The LUT only over the counts that occur.
  std::vector<std::uint8_t> lut(static_cast<std::size_t>(hi - lo) + 1);
  const double scale = total > 0.0 ? 255.0 / total : 0.0;
  double cdf = 0.0;
  for (int c = lo; c <= hi; ++c) {
    cdf += std::min<double>(hist[static_cast<std::size_t>(c)], cap);
    lut[static_cast<std::size_t>(c - lo)] = static_cast<std::uint8_t>(std::lround(scale * cdf));
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = lut[static_cast<std::size_t>(counts[i] - lo)];
}

}  // namespace murk
