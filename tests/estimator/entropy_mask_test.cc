#include "estimator/entropy_mask.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace murk::estimator {
namespace {

// Random texture (static): every region rich in gradients of all sizes.
cv::Mat Texture(cv::Size size, std::uint32_t seed) {
  cv::Mat small(size.height / 4, size.width / 4, CV_8U);
  cv::RNG rng(seed);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat t;
  cv::resize(small, t, size, 0, 0, cv::INTER_LINEAR);
  return t;
}

TEST(EntropyMask, WeightedEntropyMatchesAHandComputedValue) {
  EntropyMaskParams p;
  p.bins = 4;
  p.weight_mean = 0.5;
  p.weight_sigma = 0.25;
  const std::vector<double> w = GaussianBinWeights(p);
  // Bin centres 1/8, 3/8, 5/8, 7/8: ω = exp(−½·(±1.5)²), exp(−½·(±0.5)²).
  EXPECT_NEAR(w[0], std::exp(-1.125), 1e-12);
  EXPECT_NEAR(w[1], std::exp(-0.125), 1e-12);
  // p = (½, ¼, ¼, 0):  e = ω₀·½·ln 2 + ω₁·¼·ln 4 + ω₂·¼·ln 4
  //   = 0.324652·0.346574 + 2·0.882497·0.346574 = 0.724216
  EXPECT_NEAR(WeightedEntropy({0.5, 0.25, 0.25, 0.0}, w), 0.724216, 1e-6);
  // A single bin has no entropy; a uniform p under uniform weights gives ln N.
  EXPECT_EQ(WeightedEntropy({0.0, 1.0, 0.0, 0.0}, w), 0.0);
  EXPECT_NEAR(WeightedEntropy({0.25, 0.25, 0.25, 0.25}, {1, 1, 1, 1}), std::log(4.0), 1e-12);
}

// The integer Scharr sums give cv::Scharr + cv::magnitude bit for bit, on
// full-range random 8- and 16-bit images of odd and degenerate sizes and on
// a view into a larger image; and max g.
TEST(EntropyMask, GradientMagnitudeEqualsOpenCvScharrAndMagnitude) {
  cv::RNG rng(13);
  for (const int type : {CV_8U, CV_16U})
    for (const cv::Size size : {cv::Size(640, 512), cv::Size(33, 17), cv::Size(1, 9), cv::Size(9, 1), cv::Size(1, 1)}) {
      cv::Mat whole(size.height + 4, size.width + 6, type);
      rng.fill(whole, cv::RNG::UNIFORM, 0, type == CV_8U ? 256 : 65536);
      const cv::Mat view = whole(cv::Rect({3, 2}, size));
      for (const cv::Mat& image : {view.clone(), view}) {
        cv::Mat gx, gy, expected;
        cv::Scharr(image, gx, CV_32F, 1, 0, 1.0 / 32.0);
        cv::Scharr(image, gy, CV_32F, 0, 1, 1.0 / 32.0);
        cv::magnitude(gx, gy, expected);
        double expected_top = 0.0, g_top = -1.0;
        cv::minMaxLoc(expected, nullptr, &expected_top);
        const cv::Mat g = GradientMagnitude(image, &g_top);
        ASSERT_EQ(g.type(), CV_32F);
        ASSERT_EQ(g.size(), size);
        EXPECT_EQ(cv::norm(g, expected, cv::NORM_INF), 0.0) << "type " << type << " size " << size;
        EXPECT_EQ(g_top, expected_top) << "type " << type << " size " << size;
      }
    }
}

// σ̂ recovers the σ of white noise added to a flat frame and to a smooth
// ramp (structure up to second order cancels), in 8 and 16 bits.
TEST(EntropyMask, NoiseSigmaRecoversTheNoiseOfFlatAndSmoothFrames) {
  for (const int type : {CV_8U, CV_16U}) {
    const double scale = type == CV_8U ? 1.0 : 40.0, sigma = 4.0 * scale;
    cv::Mat flat(480, 640, CV_32F, cv::Scalar(100.0 * scale)), ramp(480, 640, CV_32F);
    for (int y = 0; y < ramp.rows; ++y)
      for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(scale * (40.0 + 0.2 * x + 0.1 * y));
    for (cv::Mat* m : {&flat, &ramp}) {
      cv::Mat noise(m->size(), CV_32F);
      cv::RNG(7).fill(noise, cv::RNG::NORMAL, 0.0, sigma);
      cv::Mat img;
      cv::Mat(*m + noise).convertTo(img, type);
      EXPECT_NEAR(NoiseSigma(img), sigma, 0.05 * sigma) << "type " << type;
    }
  }
  EXPECT_EQ(NoiseSigma(cv::Mat(100, 100, CV_8U, cv::Scalar(7))), 0.0);
}

// Sensor noise is not structure: a frame of pure noise (the dark half at
// full gain) has no candidates at any noise level, while the same noise on
// a texture leaves its regions candidates.
TEST(EntropyMask, NoiseAloneIsNoCandidateAtAnyGain) {
  for (const double sigma : {2.0, 20.0}) {
    cv::Mat noise(240, 320, CV_16S);
    cv::RNG(11).fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    cv::Mat dark, textured;
    cv::add(cv::Mat(240, 320, CV_8U, cv::Scalar(60)), noise, dark, cv::noArray(), CV_8U);
    cv::add(Texture(cv::Size(320, 240), 3), noise, textured, cv::noArray(), CV_8U);
    const RegionEntropy e_dark = ComputeRegionEntropy(dark, EntropyMaskParams{});
    const RegionEntropy e_textured = ComputeRegionEntropy(textured, EntropyMaskParams{});
    EXPECT_EQ(std::count(e_dark.candidate.begin(), e_dark.candidate.end(), true), 0) << "σ " << sigma;
    EXPECT_NEAR(e_dark.noise_sigma, sigma, 0.1 * sigma);
    EXPECT_GT(std::count(e_textured.candidate.begin(), e_textured.candidate.end(), true), 16) << "σ " << sigma;
  }
}

TEST(EntropyMask, TexturedRegionsAreCandidatesFlatOnesAreNot) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(90));
  Texture({160, 240}, 1).copyTo(img(cv::Rect(0, 0, 160, 240)));  // left half textured
  EntropyMaskParams p;
  p.grid_cols = 4;
  p.grid_rows = 3;
  const RegionEntropy e = ComputeRegionEntropy(img, p);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(e.candidate[r * 4 + c], c < 2) << c << "," << r;
}

TEST(EntropyMask, AUniformlyBlackFrameHasNoCandidates) {
  const cv::Mat black = cv::Mat::zeros(240, 320, CV_8U);
  EntropyMaskTracker tracker(EntropyMaskParams{}, true);
  for (int k = 0; k < 6; ++k) {
    const EntropyMask m = tracker.Update(black);
    EXPECT_EQ(m.candidate_count(), 0);
    EXPECT_EQ(m.usable_count(), 0);
  }
  // A black 14-bit frame too.
  const cv::Mat black16 = cv::Mat::zeros(256, 320, CV_16U);
  EXPECT_EQ(EntropyMaskTracker(EntropyMaskParams{}, true).Update(black16).candidate_count(), 0);
}

// Left: a static texture.  Right: dark regions in which dense speckles
// flicker — present every other frame, at new positions each time.
TEST(EntropyMask, FlickeringSpecklesAreRejectedByTheWindowStaticTexturePasses) {
  EntropyMaskParams p;
  p.grid_cols = 4;
  p.grid_rows = 2;
  p.window_frames = 5;
  p.min_candidate_frames = 4;
  EntropyMaskTracker tracker(p, true);
  const cv::Mat texture = Texture({160, 240}, 3);
  std::mt19937 rng(5);
  EntropyMask m;
  int rejected_speckle_frames = 0;
  for (int k = 0; k < 12; ++k) {
    cv::Mat img(240, 320, CV_8U, cv::Scalar(5));
    texture.copyTo(img(cv::Rect(0, 0, 160, 240)));
    for (int r = 0; r < 2; ++r)
      for (int c = 2; c < 4; ++c) {
        if ((k + r + c) % 2) continue;
        std::uniform_int_distribution<int> x(c * 80 + 2, c * 80 + 77), y(r * 120 + 2, r * 120 + 117);
        for (int s = 0; s < 600; ++s) cv::circle(img, {x(rng), y(rng)}, 1, cv::Scalar(250), cv::FILLED);
      }
    m = tracker.Update(img);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 4; ++c) {
        const int i = r * 4 + c;
        if (c >= 2) {
          EXPECT_FALSE(m.usable[i]) << k;                     // never usable
          rejected_speckle_frames += m.rejected[i];
          if (m.spatial.candidate[i]) {
            EXPECT_TRUE(m.rejected[i]);
          }
        } else if (k >= 3) {
          EXPECT_TRUE(m.usable[i]) << k << " region " << i;  // usable once the window has 4 hits
        }
      }
  }
  EXPECT_GT(rejected_speckle_frames, 10);  // the speckles were candidates, and were rejected
}

TEST(EntropyMask, EightAndFourteenBitVersionsOfASceneSelectTheSameRegions) {
  cv::Mat img8 = Texture({320, 240}, 9);
  img8(cv::Rect(0, 120, 200, 120)).setTo(40);  // a flat area
  cv::Mat img16;
  img8.convertTo(img16, CV_16U, 64.0, 300.0);  // 14-bit: 64 counts per 8-bit step, an offset
  EntropyMaskParams p8, p16;
  p16.gradient_floor = 64.0 * p8.gradient_floor;
  const RegionEntropy a = ComputeRegionEntropy(img8, p8), b = ComputeRegionEntropy(img16, p16);
  EXPECT_EQ(a.candidate, b.candidate);
  for (std::size_t i = 0; i < a.entropy.size(); ++i) EXPECT_NEAR(a.entropy[i], b.entropy[i], 1e-9);
  EXPECT_GT(std::count(a.candidate.begin(), a.candidate.end(), true), 10);
  EXPECT_LT(std::count(a.candidate.begin(), a.candidate.end(), true), 64);
}

TEST(EntropyMask, DisabledMaskAllowsTheWholeImage) {
  EntropyMaskTracker tracker(EntropyMaskParams{}, false);
  const EntropyMask m = tracker.Update(cv::Mat::zeros(100, 100, CV_8U));
  EXPECT_EQ(cv::countNonZero(m.PixelMask({100, 100})), 100 * 100);
}

}  // namespace
}  // namespace murk::estimator
