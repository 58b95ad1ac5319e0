// Seeded, deterministic 3-D value noise: the spatial texture of fog density
// and of surface temperature.  Value noise on the integer lattice with
// smoothstep interpolation, summed over octaves (fBm):
//   n(p) = Σ_o 0.5^o · v(2^o · p) / Σ_o 0.5^o,   v ∈ [−1, 1] per lattice point.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace murk::sim {

class ValueNoise3 {
 public:
  explicit ValueNoise3(std::uint64_t seed, int octaves = 3) : seed_(seed), octaves_(octaves) {}

  /// Noise at p (lattice units), in [−1, 1], standard deviation ≈ 0.3.
  double operator()(const Eigen::Vector3d& p) const { return (*this)(p, octaves_); }

  /// Band-limited: octave o (lattice spacing 2^−o) weighted by
  /// clamp(octaves − o, 0, 1), normalised as the full sum, so that octaves too
  /// fine for a pixel fade out, as the optics' blur would, instead of aliasing.
  double operator()(const Eigen::Vector3d& p, double octaves) const { return (*this)(p, octaves, nullptr); }

  /// Per octave, the lattice cell last sampled and its eight corner values:
  /// samples in a row of pixels mostly fall in the cell of the one before,
  /// and reuse its corners instead of hashing them again.
  struct Cache {
    struct Cell {
      bool valid{false};
      std::int64_t x{0}, y{0}, z{0};
      std::array<double, 8> corner{};
    };
    std::array<Cell, 8> octave;
  };

  /// The same value, bit for bit, with a cache (may be null) carried from
  /// one sample to the next.
  double operator()(const Eigen::Vector3d& p, double octaves, Cache* cache) const;

 private:
  double Octave(const Eigen::Vector3d& p, Cache::Cell* cell) const;
  std::uint64_t seed_;
  int octaves_;
};

}  // namespace murk::sim
