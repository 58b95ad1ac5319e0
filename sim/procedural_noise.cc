#include "sim/procedural_noise.h"

#include <algorithm>
#include <cmath>

namespace murk::sim {

double ValueNoise3::Lattice(std::int64_t x, std::int64_t y, std::int64_t z) const {
  std::uint64_t h = seed_ ^ (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL) ^
                    (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL) ^
                    (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ULL);
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ULL;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBULL;
  h ^= h >> 31;
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double ValueNoise3::Octave(const Eigen::Vector3d& p) const {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double u = smooth(p.x() - fx), v = smooth(p.y() - fy), w = smooth(p.z() - fz);
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double x00 = lerp(Lattice(ix, iy, iz), Lattice(ix + 1, iy, iz), u);
  const double x10 = lerp(Lattice(ix, iy + 1, iz), Lattice(ix + 1, iy + 1, iz), u);
  const double x01 = lerp(Lattice(ix, iy, iz + 1), Lattice(ix + 1, iy, iz + 1), u);
  const double x11 = lerp(Lattice(ix, iy + 1, iz + 1), Lattice(ix + 1, iy + 1, iz + 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

double ValueNoise3::operator()(const Eigen::Vector3d& p, double octaves) const {
  double sum = 0.0, norm = 0.0, amp = 1.0;
  Eigen::Vector3d q = p;
  for (int o = 0; o < octaves_; ++o) {
    const double w = std::clamp(octaves - o, 0.0, 1.0);
    if (w > 0.0) sum += w * amp * Octave(q);
    norm += amp;
    amp *= 0.5;
    q = 2.0 * q + Eigen::Vector3d(17.1, 5.3, 11.7);  // decorrelate octaves
  }
  return sum / norm;
}

}  // namespace murk::sim
