// Fast Gaussian noise for whole images: a table of N(0, 1) samples drawn
// once from the seed, read each frame from a random start with a random odd
// stride (odd: it visits all 2^k entries before repeating).  Pixels of one
// frame get distinct samples.  The stride matters: read contiguously, two
// frames whose ranges overlap would carry the same noise pattern shifted,
// a texture that moves on the sensor and that patch trackers lock onto.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace murk::sim {

class NoiseTable {
 public:
  explicit NoiseTable(std::uint64_t seed, std::size_t size = std::size_t{1} << 21);
  /// Starts a frame: the next `count` samples come from a random offset.
  void StartFrame();
  float Next() {
    const float n = table_[cursor_];
    cursor_ = (cursor_ + stride_) & mask_;
    return n;
  }

 private:
  std::vector<float> table_;
  std::size_t mask_;
  std::size_t cursor_{0};
  std::size_t stride_{1};
  std::mt19937_64 rng_;
};

}  // namespace murk::sim
