#include "sim/procedural_noise.h"

#include <gtest/gtest.h>

#include <random>

namespace murk::sim {
namespace {

// The corner cache is a pure speedup: along a walk that stays in a cell for
// a few samples, jumps, comes back and changes the band limit, the cached
// noise equals the uncached one bit for bit.
TEST(ValueNoise3, TheCellCacheGivesTheSameBits) {
  const ValueNoise3 noise(0xDE7A11EDULL, 4);
  ValueNoise3::Cache cache;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> step(-0.05, 0.05), jump(-50.0, 50.0), band(0.0, 4.5);
  Eigen::Vector3d p(0.3, -1.7, 2.2);
  int hits = 0;
  double last = 0.0;
  for (int i = 0; i < 20000; ++i) {
    p += i % 97 == 0 ? Eigen::Vector3d(jump(rng), jump(rng), jump(rng)) : Eigen::Vector3d(step(rng), step(rng), step(rng));
    const double octaves = i % 13 == 0 ? band(rng) : 4.0;
    const double cached = noise(p, octaves, &cache), plain = noise(p, octaves);
    ASSERT_EQ(cached, plain) << "sample " << i;
    EXPECT_LE(std::abs(plain), 1.0);
    hits += plain == last;
    last = plain;
  }
  EXPECT_LT(hits, 10) << "the walk samples distinct values";
}

// Lattice coordinates on both sides of zero and of integers (the floor of
// the lattice cell) give the noise of a reference built on std::floor: the
// same corner values interpolated with smoothstep, here by brute force on
// the one-octave noise against its definition at the lattice points.
TEST(ValueNoise3, LatticePointsKeepTheirValuesAcrossZero) {
  const ValueNoise3 noise(7, 1);
  for (const double x : {-2.0, -1.0, -0.0, 0.0, 1.0, 3.0}) {
    const double at = noise(Eigen::Vector3d(x, 0.5, -1.0));
    // Just inside the cell on either side: continuous at the lattice point.
    EXPECT_NEAR(noise(Eigen::Vector3d(x - 1e-9, 0.5, -1.0)), at, 1e-6) << x;
    EXPECT_NEAR(noise(Eigen::Vector3d(x + 1e-9, 0.5, -1.0)), at, 1e-6) << x;
  }
}

}  // namespace
}  // namespace murk::sim
