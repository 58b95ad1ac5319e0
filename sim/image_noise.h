// Fast Gaussian noise for whole images: a table of N(0, 1) samples drawn
// once from the seed, read each frame in blocks of kBlock contiguous
// samples (one cache line), the blocks from a random start with a random
// odd stride (odd: it visits all blocks of the 2^k-entry table before
// repeating) and the samples within each block in an order permuted per
// frame (index XOR a random mask).  Pixels of one frame get distinct
// samples as long as a frame draws at most the table's size.  The stride
// matters: read contiguously, two frames whose ranges overlap would carry
// the same noise pattern shifted, a texture that moves on the sensor and
// that patch trackers lock onto; with blocks read at a stride, what two
// frames share are runs of kBlock samples scattered to unrelated places,
// with no common displacement (a coherent one needs equal strides, odds of
// one in the number of blocks).  A block is one cache line: a frame costs
// one table miss per kBlock draws, not one per draw.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace murk::sim {

class NoiseTable {
 public:
  static constexpr std::size_t kBlock = 16;  // samples read contiguously (64 bytes)

  /// `size`: a power of two, at least kBlock.
  explicit NoiseTable(std::uint64_t seed, std::size_t size = std::size_t{1} << 21);

  /// One frame's draws.  A copy replays them: the dust-free twin of a frame
  /// gets the same noise as the frame.
  class Stream {
   public:
    /// The next n draws, into out[0..n).
    void Fill(float* out, std::size_t n) {
      while (n > 0) {
        const float* block = table_ + block_ * kBlock;
        const std::size_t take = std::min(n, kBlock - within_);
        for (std::size_t k = 0; k < take; ++k) out[k] = block[(within_ + k) ^ permute_];
        out += take;
        n -= take;
        within_ += take;
        if (within_ == kBlock) {
          within_ = 0;
          block_ = (block_ + stride_) & block_mask_;
        }
      }
    }

   private:
    friend class NoiseTable;
    Stream(const float* table, std::size_t block_mask, std::size_t block, std::size_t stride, std::size_t permute)
        : table_(table), block_mask_(block_mask), block_(block), stride_(stride), permute_(permute) {}
    const float* table_;
    std::size_t block_mask_, block_, stride_, permute_;
    std::size_t within_{0};  // draws taken from the current block
  };

  /// Starts a frame: its blocks come from a random offset with a random odd
  /// stride, each read in a random order.
  Stream StartFrame();

 private:
  std::vector<float> table_;
  std::size_t block_mask_;
  std::mt19937_64 rng_;
};

}  // namespace murk::sim
