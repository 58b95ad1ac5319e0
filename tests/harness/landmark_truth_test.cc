// The landmark score against truth: a landmark is anchored to the surface
// point under its first pixel, then compared with that point's true pixel
// and inverse distance as the camera moves.
#include "harness/landmark_truth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace murk {
namespace {

const CameraIntrinsics kIntrinsics{320, 240, 250.0, 250.0, 159.5, 119.5, 0.0, 0.0, 0.0, 0.0};

estimator::FilterState OneLandmark(long id, const Eigen::Vector3d& bearing, double rho) {
  estimator::FilterState x;
  x.landmarks.resize(2);
  estimator::LandmarkState& l = x.landmarks[1];
  l.active = true;
  l.camera = 0;
  l.id = id;
  l.rho = rho;
  estimator::SetBearing(l, bearing.normalized());
  return x;
}

TEST(LandmarkTruth, FollowsTheSurfacePointUnderTheFirstPixel) {
  const CameraModel model(kIntrinsics);
  LandmarkTruth truth({model, model});
  const cv::Mat wall(kIntrinsics.height, kIntrinsics.width, CV_32F, cv::Scalar(5.0f));  // z = 5 m
  const Eigen::Vector3d mu0 = model.Unproject(Eigen::Vector2d(200.0, 100.0));
  estimator::FilterState x = OneLandmark(7, mu0, 0.3);
  const Eigen::MatrixXd P = 0.01 * Eigen::MatrixXd::Identity(x.dim(), x.dim());
  EXPECT_TRUE(truth.Observe(0, 0, Eigen::Isometry3d::Identity(), wall, x, P).empty()) << "first sight anchors";

  // One metre closer: the point is at z = 4 in the camera.
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector3d X_W = 5.0 / mu0.normalized().z() * mu0.normalized();
  const Eigen::Vector3d p_C = X_W - T_W_C.translation();
  x = OneLandmark(7, p_C, 1.1 / p_C.norm());
  auto rows = truth.Observe(1, 0, T_W_C, wall, x, P);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].PixelError(), 0.0, 1e-9);
  EXPECT_NEAR(rows[0].true_rho, 1.0 / p_C.norm(), 1e-12);
  EXPECT_NEAR(std::log(rows[0].rho / rows[0].true_rho), std::log(1.1), 1e-12);
  EXPECT_NEAR(rows[0].sigma_rho, 0.1, 1e-12);

  // The tracker slid 2 px to the right of the point.
  Eigen::Vector2d uv;
  ASSERT_TRUE(model.Project(p_C, &uv));
  x = OneLandmark(7, model.Unproject(uv + Eigen::Vector2d(2.0, 0.0)), 0.25);
  rows = truth.Observe(2, 0, T_W_C, wall, x, P);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].PixelError(), 2.0, 1e-6);

  // Another camera's frame leaves camera 0's anchors alone; a new landmark
  // in the same slot (a new id) is anchored afresh.
  EXPECT_TRUE(truth.Observe(3, 1, T_W_C, wall, x, P).empty());
  EXPECT_EQ(truth.Observe(4, 0, T_W_C, wall, x, P).size(), 1u);
  x = OneLandmark(8, model.Unproject(Eigen::Vector2d(60.0, 200.0)), 0.25);
  EXPECT_TRUE(truth.Observe(5, 0, T_W_C, wall, x, P).empty());
  x = OneLandmark(7, model.Unproject(uv), 0.25);
  EXPECT_TRUE(truth.Observe(6, 0, T_W_C, wall, x, P).empty()) << "id 7 was removed: anchored again";
}

}  // namespace
}  // namespace murk
