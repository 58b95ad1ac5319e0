#include "sim/procedural_noise.h"

#include <algorithm>
#include <cmath>

namespace murk::sim {

namespace {

constexpr std::uint64_t kHashX = 0x9E3779B97F4A7C15ULL, kHashY = 0xC2B2AE3D27D4EB4FULL,
                        kHashZ = 0x165667B19E3779F9ULL;

// v at a lattice point (x, y, z): SplitMix64's finaliser of its key
// seed ^ x·kHashX ^ y·kHashY ^ z·kHashZ, mapped to [−1, 1).
inline double Finish(std::uint64_t h) {
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ULL;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBULL;
  h ^= h >> 31;
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

// ⌊x⌋ for |x| < 2⁶³, the same double as std::floor, inline: without
// SSE4.1's roundsd, std::floor is a call into libm, three per octave.
inline double Floor(double x) {
  const double t = static_cast<double>(static_cast<std::int64_t>(x));  // toward zero
  return t > x ? t - 1.0 : t;
}

}  // namespace

double ValueNoise3::Octave(const Eigen::Vector3d& p, Cache::Cell* cell) const {
  const double fx = Floor(p.x()), fy = Floor(p.y()), fz = Floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double u = smooth(p.x() - fx), v = smooth(p.y() - fy), w = smooth(p.z() - fz);
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  Cache::Cell local;
  Cache::Cell& c = cell ? *cell : local;
  if (!c.valid || c.x != ix || c.y != iy || c.z != iz) {
    // The eight corners' keys from six products (XOR is associative), in
    // the order (x, y, z) = 000, 100, 010, 110, 001, 101, 011, 111.
    const std::uint64_t x0 = seed_ ^ (static_cast<std::uint64_t>(ix) * kHashX),
                        x1 = seed_ ^ (static_cast<std::uint64_t>(ix + 1) * kHashX);
    const std::uint64_t y0 = static_cast<std::uint64_t>(iy) * kHashY, y1 = static_cast<std::uint64_t>(iy + 1) * kHashY;
    const std::uint64_t z0 = static_cast<std::uint64_t>(iz) * kHashZ, z1 = static_cast<std::uint64_t>(iz + 1) * kHashZ;
    c.corner = {Finish(x0 ^ y0 ^ z0), Finish(x1 ^ y0 ^ z0), Finish(x0 ^ y1 ^ z0), Finish(x1 ^ y1 ^ z0),
                Finish(x0 ^ y0 ^ z1), Finish(x1 ^ y0 ^ z1), Finish(x0 ^ y1 ^ z1), Finish(x1 ^ y1 ^ z1)};
    c.valid = true;
    c.x = ix;
    c.y = iy;
    c.z = iz;
  }
  const std::array<double, 8>& k = c.corner;
  const double x00 = lerp(k[0], k[1], u);
  const double x10 = lerp(k[2], k[3], u);
  const double x01 = lerp(k[4], k[5], u);
  const double x11 = lerp(k[6], k[7], u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

double ValueNoise3::operator()(const Eigen::Vector3d& p, double octaves, Cache* cache) const {
  double sum = 0.0, norm = 0.0, amp = 1.0;
  Eigen::Vector3d q = p;
  for (int o = 0; o < octaves_; ++o) {
    const double w = std::clamp(octaves - o, 0.0, 1.0);
    if (w > 0.0) sum += w * amp * Octave(q, cache && o < 8 ? &cache->octave[static_cast<std::size_t>(o)] : nullptr);
    norm += amp;
    amp *= 0.5;
    q = 2.0 * q + Eigen::Vector3d(17.1, 5.3, 11.7);  // decorrelate octaves
  }
  return sum / norm;
}

}  // namespace murk::sim
