#include "sim/image_noise.h"

#include <stdexcept>

namespace murk::sim {

NoiseTable::NoiseTable(std::uint64_t seed, std::size_t size)
    : table_(size), block_mask_(size / kBlock - 1), rng_(seed) {
  if (size < kBlock || (size & (size - 1)) != 0)
    throw std::invalid_argument("NoiseTable: the size must be a power of two of at least 16");
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (auto& n : table_) n = normal(rng_);
}

NoiseTable::Stream NoiseTable::StartFrame() {
  const std::size_t block = static_cast<std::size_t>(rng_()) & block_mask_;
  const std::size_t stride = (static_cast<std::size_t>(rng_()) & block_mask_) | 1;
  const std::size_t permute = static_cast<std::size_t>(rng_()) & (kBlock - 1);
  return Stream(table_.data(), block_mask_, block, stride, permute);
}

}  // namespace murk::sim
