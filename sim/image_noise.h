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

  /// One frame's draws.  A copy replays them: the dust-free twin of a frame
  /// gets the same noise as the frame.
  class Stream {
   public:
    float Next() {
      const float n = table_[cursor_];
      cursor_ = (cursor_ + stride_) & mask_;
      return n;
    }

   private:
    friend class NoiseTable;
    Stream(const float* table, std::size_t mask, std::size_t cursor, std::size_t stride)
        : table_(table), mask_(mask), cursor_(cursor), stride_(stride) {}
    const float* table_;
    std::size_t mask_, cursor_, stride_;
  };

  /// Starts a frame: its samples come from a random offset with a random odd stride.
  Stream StartFrame();

 private:
  std::vector<float> table_;
  std::size_t mask_;
  std::mt19937_64 rng_;
};

}  // namespace murk::sim
