#include "estimator/patch.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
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
  const PhotometricLinearization at = LinearizePatch(p1, patch, u0, params, 1e9);
  ASSERT_TRUE(at.valid);
  EXPECT_NEAR(at.gain, 1.2, 0.02);
  EXPECT_LT((at.A.inverse() * at.b).norm(), 0.05);
  // Off by (1.5, −1.0) px: one Gauss–Newton step A·Δu = −b points back.
  const Eigen::Vector2d off(1.5, -1.0);
  const PhotometricLinearization lin = LinearizePatch(p1, patch, u0 + off, params, 1e9);
  ASSERT_TRUE(lin.valid);
  const Eigen::Vector2d step = -lin.A.inverse() * lin.b;
  EXPECT_LT((step + off).norm(), 0.35 * off.norm()) << "step " << step.transpose();
}

INSTANTIATE_TEST_SUITE_P(BitDepths, PatchShift, ::testing::Values(CV_8U, CV_16U));

TEST(Patch, FlatImageIsNotUsableAndBorderPatchesDoNotFit) {
  const cv::Mat flat(240, 320, CV_8U, cv::Scalar(90));
  const ImagePyramid p(flat, 3);
  MultilevelPatch patch;
  const PatchParams params;
  ASSERT_TRUE(ExtractPatch(p, Eigen::Vector2d(160, 120), params, &patch));
  EXPECT_FALSE(LinearizePatch(p, patch, Eigen::Vector2d(160, 120), params, 10.0).valid);
  EXPECT_FALSE(ExtractPatch(p, Eigen::Vector2d(3, 120), params, &patch));
}

}  // namespace
}  // namespace murk::estimator
