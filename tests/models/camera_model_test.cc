#include "models/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace murk {
namespace {

const CameraIntrinsics kLens{644, 482, 455.0, 452.0, 321.5, 240.5, -0.08, 0.02, 0.001, -0.0015};

TEST(CameraModel, ProjectThenUnprojectIsTheSameRay) {
  const CameraModel cam(kLens);
  for (double x : {-1.2, -0.4, 0.0, 0.5, 1.1})
    for (double y : {-0.9, 0.0, 0.3, 0.8}) {
      const Eigen::Vector3d p_C(x, y, 2.0);
      Eigen::Vector2d uv;
      if (!cam.Project(p_C, &uv)) continue;
      EXPECT_LT((cam.Unproject(uv) - p_C.normalized()).norm(), 1e-9) << x << "," << y;
    }
}

TEST(CameraModel, ProjectionJacobianMatchesFiniteDifferences) {
  const CameraModel cam(kLens);
  const double h = 1e-6;
  for (const Eigen::Vector3d& p_C : {Eigen::Vector3d(0.3, -0.2, 1.5), Eigen::Vector3d(-1.0, 0.6, 2.5),
                                    Eigen::Vector3d(0.0, 0.0, 4.0)}) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam.Project(p_C, &uv, &J));
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d hi, lo;
      cam.Project(p_C + h * Eigen::Vector3d::Unit(i), &hi);
      cam.Project(p_C - h * Eigen::Vector3d::Unit(i), &lo);
      EXPECT_LT(((hi - lo) / (2 * h) - J.col(i)).norm(), 1e-4 * (1.0 + J.col(i).norm())) << i;
    }
  }
}

TEST(CameraModel, DistortionJacobianMatchesFiniteDifferencesAndUndistortInverts) {
  const CameraModel cam(kLens);
  const double h = 1e-7;
  for (const Eigen::Vector2d& x_n : {Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(-0.6, 0.4)}) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d x_d = cam.Distort(x_n, &J);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d d = (cam.Distort(x_n + h * Eigen::Vector2d::Unit(i)) -
                                 cam.Distort(x_n - h * Eigen::Vector2d::Unit(i))) / (2 * h);
      EXPECT_LT((d - J.col(i)).norm(), 1e-6) << i;
    }
    EXPECT_LT((cam.Undistort(x_d) - x_n).norm(), 1e-12);
  }
}

TEST(CameraModel, PointsBehindOrOutsideDoNotProject) {
  const CameraModel cam(kLens);
  Eigen::Vector2d uv;
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, -1), &uv));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(10, 0, 1), &uv));
  EXPECT_TRUE(cam.Project(Eigen::Vector3d(0, 0, 1), &uv));
  EXPECT_TRUE(uv.isApprox(Eigen::Vector2d(kLens.cx, kLens.cy)));
}

// An equidistant (fisheye) lens like a wide-angle LWIR core's.
CameraIntrinsics Equidistant() {
  CameraIntrinsics k = kLens;
  k.distortion = DistortionModel::kEquidistant;
  k.p1 = k.p2 = 0.0;
  k.k1 = -0.0125;
  k.k2 = 0.045;
  k.k3 = -0.052;
  k.k4 = 0.018;
  return k;
}

TEST(CameraModel, EquidistantIsTheClosedForm) {
  const CameraIntrinsics k = Equidistant();
  const CameraModel cam(k);
  for (const Eigen::Vector2d& x_n : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(-0.9, 0.7), Eigen::Vector2d(1e-9, 0)}) {
    const double r = x_n.norm(), t = std::atan(r);
    const double t_d = t * (1 + k.k1 * t * t + k.k2 * std::pow(t, 4) + k.k3 * std::pow(t, 6) + k.k4 * std::pow(t, 8));
    EXPECT_LT((cam.Distort(x_n) - x_n * (t_d / r)).norm(), 1e-15) << x_n.transpose();
  }
}

TEST(CameraModel, EquidistantJacobianMatchesFiniteDifferencesAndUndistortInverts) {
  const CameraModel cam(Equidistant());
  const double h = 1e-7;
  for (const Eigen::Vector2d& x_n : {Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(-0.9, 0.7),
                                     Eigen::Vector2d(1.6, 0.2), Eigen::Vector2d(1e-5, -2e-5)}) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d x_d = cam.Distort(x_n, &J);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d d = (cam.Distort(x_n + h * Eigen::Vector2d::Unit(i)) -
                                 cam.Distort(x_n - h * Eigen::Vector2d::Unit(i))) / (2 * h);
      EXPECT_LT((d - J.col(i)).norm(), 1e-6) << x_n.transpose() << " column " << i;
    }
    EXPECT_LT((cam.Undistort(x_d) - x_n).norm(), 1e-12 * (1 + x_n.norm())) << x_n.transpose();
  }
}

TEST(CameraModel, EquidistantProjectsAndUnprojectsTheSameRay) {
  const CameraModel cam(Equidistant());
  const double h = 1e-6;
  for (const Eigen::Vector3d& p_C : {Eigen::Vector3d(0.3, -0.2, 1.5), Eigen::Vector3d(-1.0, 0.6, 2.5)}) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam.Project(p_C, &uv, &J));
    EXPECT_LT((cam.Unproject(uv) - p_C.normalized()).norm(), 1e-9);
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d hi, lo;
      cam.Project(p_C + h * Eigen::Vector3d::Unit(i), &hi);
      cam.Project(p_C - h * Eigen::Vector3d::Unit(i), &lo);
      EXPECT_LT(((hi - lo) / (2 * h) - J.col(i)).norm(), 1e-4 * (1.0 + J.col(i).norm())) << i;
    }
    // The templated projection (the calibrator's) gives the same pixel.
    const CameraIntrinsics& k = cam.intrinsics();
    const double K[4] = {k.fx, k.fy, k.cx, k.cy};
    const std::array<double, 4> d = k.Coefficients();
    double uv_t[2];
    ASSERT_TRUE(ProjectPoint(k.distortion, K, d.data(), p_C.data(), uv_t));
    EXPECT_EQ(uv_t[0], uv.x());
    EXPECT_EQ(uv_t[1], uv.y());
  }
}

TEST(CameraModel, CoefficientsTheModelDoesNotHaveAreRefused) {
  CameraIntrinsics k = Equidistant();
  k.p1 = 0.001;
  EXPECT_THROW(CameraModel{k}, ConfigError);
  k = kLens;
  k.k3 = 0.01;
  EXPECT_THROW(CameraModel{k}, ConfigError);
}

}  // namespace
}  // namespace murk
