// The 8-bit AGC of thermal cores: plateau histogram equalisation of raw
// counts,
//   out(c) = 255·Σ_{c' ≤ c} min(h(c'), q·N) / Σ_{c'} min(h(c'), q·N),
// h the histogram of the counts, N the pixel count, q the plateau (0.4 %).
// Each count value gets its share of the pixels rather than of the range, so
// that a hot object 1000 counts above the room does not crush the room's
// few-count texture into one or two grey levels; the plateau keeps a large
// uniform area from spreading its noise over the whole range.
// Used for the thermal view people look at and for the estimator's corner
// detector (the paper: thermal images "require techniques such as histogram
// equalization"); the photometric update keeps the raw counts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace murk {

constexpr double kAgcPlateau = 0.004;

/// `n` counts at `counts` → `n` 8-bit values at `out`.
void PlateauEqualise(const std::uint16_t* counts, std::size_t n, std::uint8_t* out, double plateau = kAgcPlateau);

}  // namespace murk
