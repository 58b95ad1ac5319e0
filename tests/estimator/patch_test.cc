#include "estimator/patch.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace murk::estimator {
namespace {

// A smooth random texture, in 8-bit or 14-bit-in-16 units.
cv::Mat Texture(int type, double scale, double offset) {
  cv::Mat noise(240, 320, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::normalize(noise, noise, 0.0, 1.0, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, type, scale, offset);
  return out;
}

class PatchShift : public ::testing::TestWithParam<int> {};

TEST_P(PatchShift, ReducedEquationRecoversAKnownShiftUnderGainAndOffset) {
  const bool thermal = GetParam() == CV_16U;
  const cv::Mat image = Texture(GetParam(), thermal ? 3000.0 : 200.0, thermal ? 6000.0 : 20.0);
  // The same scene, brighter and offset: α = 1.2, β = 15 (or 300 counts).
  cv::Mat brighter;
  image.convertTo(brighter, GetParam(), 1.2, thermal ? 300.0 : 15.0);
  const ImagePyramid p0(image, 3), p1(brighter, 3);
  const PatchParams params;
  MultilevelPatch patch;
  const Eigen::Vector2d u0(161.3, 118.7);
  ASSERT_TRUE(ExtractPatch(p0, u0, params, &patch));
  // At the true location: b ≈ 0; the fit finds the gain.
  const PhotometricLinearization at = LinearizePatch(p1, patch, u0, Eigen::Matrix2d::Identity(), params, 1e9);
  ASSERT_TRUE(at.valid);
  EXPECT_NEAR(at.gain, 1.2, 0.02);
  EXPECT_LT((at.A.inverse() * at.b).norm(), 0.05);
  // Off by (1.5, −1.0) px: one Gauss–Newton step A·Δu = −b points back.
  const Eigen::Vector2d off(1.5, -1.0);
  const PhotometricLinearization lin = LinearizePatch(p1, patch, u0 + off, Eigen::Matrix2d::Identity(), params, 1e9);
  ASSERT_TRUE(lin.valid);
  const Eigen::Vector2d step = -lin.A.inverse() * lin.b;
  EXPECT_LT((step + off).norm(), 0.35 * off.norm()) << "step " << step.transpose();
}

INSTANTIATE_TEST_SUITE_P(BitDepths, PatchShift, ::testing::Values(CV_8U, CV_16U));

// The scene seen 1.3× larger and turned by 0.2 rad about the landmark's
// pixel (an approach and a roll): through the true warp the patch fits and
// a step from an offset points back; unwarped it fits far worse.
TEST(Patch, AScaledAndTurnedViewMatchesThroughItsWarp) {
  const cv::Mat image = Texture(CV_8U, 200.0, 20.0);
  const Eigen::Vector2d u0(161.3, 118.7);
  const double s = 1.3, a = 0.2;
  Eigen::Matrix2d W;
  W << s * std::cos(a), -s * std::sin(a), s * std::sin(a), s * std::cos(a);
  // Image 2 at u0 + W·d shows image 1 at u0 + d.
  const Eigen::Matrix2d Wi = W.inverse();
  const Eigen::Vector2d t = u0 - Wi * u0;
  const cv::Mat to_first = (cv::Mat_<double>(2, 3) << Wi(0, 0), Wi(0, 1), t.x(), Wi(1, 0), Wi(1, 1), t.y());
  cv::Mat seen;
  cv::warpAffine(image, seen, to_first, image.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  const ImagePyramid p0(image, 3), p1(seen, 3);
  const PatchParams params;
  MultilevelPatch patch;
  ASSERT_TRUE(ExtractPatch(p0, u0, params, &patch));
  const PhotometricLinearization warped = LinearizePatch(p1, patch, u0, W, params, 1e9);
  const PhotometricLinearization plain = LinearizePatch(p1, patch, u0, Eigen::Matrix2d::Identity(), params, 1e9);
  ASSERT_TRUE(warped.valid);
  ASSERT_TRUE(plain.valid);
  std::printf("mean |residual|: warped %.2f, unwarped %.2f\n", warped.mean_abs_residual, plain.mean_abs_residual);
  EXPECT_LT(warped.mean_abs_residual, 0.25 * plain.mean_abs_residual)
      << warped.mean_abs_residual << " vs " << plain.mean_abs_residual;
  EXPECT_LT((warped.A.inverse() * warped.b).norm(), 0.1);
  const Eigen::Vector2d off(1.5, -1.0);
  const PhotometricLinearization lin = LinearizePatch(p1, patch, u0 + off, W, params, 1e9);
  ASSERT_TRUE(lin.valid);
  const Eigen::Vector2d step = -lin.A.inverse() * lin.b;
  EXPECT_LT((step + off).norm(), 0.35 * off.norm()) << "step " << step.transpose();
}

// The fit's variance of unit weight is the samples' noise variance: a clean
// template against the same scene with Gaussian noise σ = 20 counts added
// (level 0 only and samples on pixel centres, so neither the pyramid nor
// the interpolation filters the noise), averaged over
// 200 patches, gives σ̂² = σ² within 5 %.
TEST(Patch, ResidualVarianceEstimatesTheSampleNoise) {
  const cv::Mat image = Texture(CV_16U, 3000.0, 6000.0);
  cv::Mat noise(image.size(), CV_32F), noisy;
  cv::RNG rng(11);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 20.0);
  cv::Mat as_float;
  image.convertTo(as_float, CV_32F);
  cv::Mat(as_float + noise).convertTo(noisy, CV_16U);
  PatchParams params;
  params.first_level = params.last_level = 0;
  const ImagePyramid clean(image, 1), seen(noisy, 1);
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector2d u(20.5 + 14.0 * i, 20.5 + 20.0 * j);  // samples on pixel centres
      MultilevelPatch patch;
      ASSERT_TRUE(ExtractPatch(clean, u, params, &patch));
      const PhotometricLinearization lin = LinearizePatch(seen, patch, u, Eigen::Matrix2d::Identity(), params, 1e9);
      ASSERT_TRUE(lin.valid);
      sum += lin.residual_variance;
      ++n;
    }
  const double mean = sum / n;
  std::printf("mean residual variance %.1f counts² (σ² = 400)\n", mean);
  EXPECT_NEAR(mean, 400.0, 20.0);
}

TEST(Patch, FlatImageIsNotUsableAndBorderPatchesDoNotFit) {
  const cv::Mat flat(240, 320, CV_8U, cv::Scalar(90));
  const ImagePyramid p(flat, 3);
  MultilevelPatch patch;
  const PatchParams params;
  ASSERT_TRUE(ExtractPatch(p, Eigen::Vector2d(160, 120), params, &patch));
  EXPECT_FALSE(LinearizePatch(p, patch, Eigen::Vector2d(160, 120), Eigen::Matrix2d::Identity(), params, 10.0).valid);
  EXPECT_FALSE(ExtractPatch(p, Eigen::Vector2d(3, 120), params, &patch));
}

TEST(Pyramid, LevelsAreBitForBitPyrDownOfTheFloatImage) {
  // Full-range random pixels (the largest sums), even and odd sizes.
  for (const int type : {CV_8U, CV_16U})
    for (const cv::Size size : {cv::Size(644, 482), cv::Size(640, 512), cv::Size(31, 17), cv::Size(4, 3)}) {
      cv::Mat image(size, type);
      cv::RNG rng(11);
      rng.fill(image, cv::RNG::UNIFORM, 0, type == CV_8U ? 256 : 65536);
      std::vector<cv::Mat> expected(3);
      image.convertTo(expected[0], CV_32F);
      for (int l = 1; l < 3; ++l) cv::pyrDown(expected[l - 1], expected[l]);
      const ImagePyramid all(image, 3), upper(image, 3, 1);
      EXPECT_TRUE(upper.level(0).empty());
      for (int l = 0; l < 3; ++l) {
        ASSERT_EQ(all.level(l).size(), expected[l].size()) << size << " level " << l;
        EXPECT_EQ(cv::norm(all.level(l), expected[l], cv::NORM_INF), 0.0) << size << " level " << l;
        if (l > 0) {
          EXPECT_EQ(cv::norm(upper.level(l), expected[l], cv::NORM_INF), 0.0) << size << " level " << l;
        }
      }
    }
}

}  // namespace
}  // namespace murk::estimator
