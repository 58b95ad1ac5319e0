#include "calibration/sensor_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace murk::calibration {
namespace {

// Parseval: the PSD integrates to the variance; a tone's power sits in its
// band with rms A/√2; white noise of density N has rms N·√(hi − lo) in a band.
TEST(SensorStatistics, WelchPsdIntegratesToTheVarianceAndPlacesATone) {
  const double fs = 200.0;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  const double density = 0.02;  // unit/√Hz, one-sided
  std::vector<double> x;
  for (int k = 0; k < 40'000; ++k)
    x.push_back(0.3 * std::sin(2.0 * M_PI * 37.0 * k / fs) + density * std::sqrt(fs / 2.0) * normal(rng) + 5.0);
  const Spectrum s = WelchPsd(x, fs, 256);
  double variance = 0.0, mean = 0.0;
  for (double v : x) mean += v / x.size();
  for (double v : x) variance += (v - mean) * (v - mean) / x.size();
  EXPECT_NEAR(BandRms(s, 0.0, 100.0), std::sqrt(variance), 0.02 * std::sqrt(variance));
  const double tone_band = BandRms(s, 30.0, 45.0);
  const double noise_in_band = density * std::sqrt(15.0);
  EXPECT_NEAR(tone_band, std::hypot(0.3 / std::sqrt(2.0), noise_in_band), 0.01);
  EXPECT_NEAR(BandRms(s, 50.0, 100.0), density * std::sqrt(50.0), 0.05 * density * std::sqrt(50.0));
}

// White noise of density N and a random walk K: the Allan deviation is
// N/√τ + … and the Kalibr-style fit reads both back within 10 %.
TEST(SensorStatistics, AllanFitRecoversWhiteNoiseAndRandomWalk) {
  const double fs = 100.0, n_density = 2e-3, k_walk = 2e-4;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> x;
  double bias = 0.0;
  for (int k = 0; k < 2 * 3600 * 100; ++k) {
    x.push_back(bias + n_density * std::sqrt(fs) * normal(rng));
    bias += k_walk / std::sqrt(fs) * normal(rng);
  }
  const std::vector<int> m = AllanClusterSizes(x.size());
  std::vector<double> tau;
  for (int v : m) tau.push_back(v / fs);
  const std::vector<double> adev = AllanDeviation(x, 1.0 / fs, m);
  EXPECT_NEAR(adev[0], n_density * std::sqrt(fs), 0.02 * n_density * std::sqrt(fs));  // τ = 1/fs
  const AllanNoise fit = FitAllanNoise(tau, adev);
  EXPECT_NEAR(fit.white_density / n_density, 1.0, 0.1);
  EXPECT_NEAR(fit.random_walk / k_walk, 1.0, 0.1);
  EXPECT_TRUE(fit.random_walk_bounded);
}

TEST(SensorStatistics, SampleIntervalsSeeJitterGapsAndDisorder) {
  std::vector<std::int64_t> t;
  for (int k = 0; k < 1000; ++k) t.push_back(k * 5'000'000LL + (k % 10 == 3 ? 300'000 : 0));  // every 10th late
  t[500] = t[499] + 20'000'000;  // a gap
  for (std::size_t k = 501; k < t.size(); ++k) t[k] += 15'000'000;
  std::swap(t[700], t[701]);
  const IntervalStats s = SampleIntervals(t);
  EXPECT_EQ(s.samples, 1000);
  EXPECT_NEAR(s.median_s, 0.005, 1e-12);
  EXPECT_NEAR(s.jitter_p99_s, 0.0003, 1e-9);
  EXPECT_NEAR(s.gaps_share, 3.0 / 999.0, 1e-9);  // the gap, and the swapped pair's 10 ms on each side
  EXPECT_NEAR(s.out_of_order_share, 1.0 / 999.0, 1e-9);
}

// A sharp step edge has more gradient energy and Laplacian variance than
// the same edge blurred.
TEST(SensorStatistics, SharpnessFallsWithBlur) {
  const int w = 64, h = 32;
  std::vector<float> sharp(w * h), blurred(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      sharp[y * w + x] = x < w / 2 ? 0.2f : 0.8f;
      blurred[y * w + x] = static_cast<float>(0.5 + 0.3 * std::tanh((x - w / 2 + 0.5) / 3.0));
    }
  const Sharpness a = ImageSharpness(sharp.data(), w, h), b = ImageSharpness(blurred.data(), w, h);
  EXPECT_GT(a.gradient_energy, 2.0 * b.gradient_energy);
  EXPECT_GT(a.laplacian_variance, 4.0 * b.laplacian_variance);
  EXPECT_NEAR(a.gradient_energy, 2.0 * 0.09 / (w - 2), 1e-6);  // two columns of (0.6/2)² per row
}

}  // namespace
}  // namespace murk::calibration
