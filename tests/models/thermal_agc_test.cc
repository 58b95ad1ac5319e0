#include "models/thermal_agc.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace murk {
namespace {

// A room at 8000 ± 10 counts of texture filling 95 % of the frame and a hot
// radiator 1000 counts above it on 5 %: a linear stretch over the whole
// range gives the room 255·20/1020 ≈ 5 grey levels; equalisation gives it
// most of the 8 bits, and keeps the order of the counts.
TEST(ThermalAgc, TheRoomKeepsItsTextureBesideAHotRadiator) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> room(7990, 8010), hot(8900, 9020);
  std::vector<std::uint16_t> counts(20000);
  for (std::size_t i = 0; i < counts.size(); ++i)
    counts[i] = static_cast<std::uint16_t>(i % 20 == 0 ? hot(rng) : room(rng));
  std::vector<std::uint8_t> out(counts.size());
  PlateauEqualise(counts.data(), counts.size(), out.data());
  int room_lo = 255, room_hi = 0;
  for (std::size_t i = 0; i < counts.size(); ++i)
    if (counts[i] < 8500) {
      room_lo = std::min<int>(room_lo, out[i]);
      room_hi = std::max<int>(room_hi, out[i]);
    }
  EXPECT_GT(room_hi - room_lo, 150) << "the room's 20 counts";
  for (std::size_t i = 0; i < counts.size(); ++i)
    for (std::size_t j : {i + 1, i + 7}) {
      if (j < counts.size() && counts[i] < counts[j]) {
        ASSERT_LE(out[i], out[j]);
      }
    }
}

// A flat frame of 1.5-count noise with a small warm object spanning 200
// counts on 2 % of the pixels: plain equalisation gives the object its 2 %
// of the grey range (about 5 levels) and the noise the rest; the plateau caps
// the noise's few count values, so the object keeps its gradation.
TEST(ThermalAgc, ThePlateauKeepsASmallWarmObjectFromBeingSqueezedByTheNoise) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 1.5);
  std::vector<std::uint16_t> counts(100000);
  for (std::size_t i = 0; i < counts.size(); ++i)
    counts[i] = static_cast<std::uint16_t>(i < 2000 ? 8300 + (i % 200) : 8000 + std::lround(noise(rng)));
  auto object_range = [&](double plateau) {
    std::vector<std::uint8_t> out(counts.size());
    PlateauEqualise(counts.data(), counts.size(), out.data(), plateau);
    const auto [lo, hi] = std::minmax_element(out.begin(), out.begin() + 2000);
    return *hi - *lo;
  };
  EXPECT_GT(object_range(kAgcPlateau), 50);
  EXPECT_LT(object_range(1.0), 10) << "plain equalisation";
}

}  // namespace
}  // namespace murk
