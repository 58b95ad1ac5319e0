#include "sim/image_noise.h"

namespace murk::sim {

NoiseTable::NoiseTable(std::uint64_t seed, std::size_t size) : table_(size), mask_(size - 1), rng_(seed) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (auto& n : table_) n = normal(rng_);
}

NoiseTable::Stream NoiseTable::StartFrame() {
  const std::size_t cursor = static_cast<std::size_t>(rng_()) & mask_;
  const std::size_t stride = (static_cast<std::size_t>(rng_()) & mask_) | 1;
  return Stream(table_.data(), mask_, cursor, stride);
}

}  // namespace murk::sim
