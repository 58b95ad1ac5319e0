// models/geometry.h on random rotations: Exp and Log invert each other, the
// right Jacobian matches finite differences of Exp near 0, in the middle
// and near π, and yaw, tilt and the angles between rotations match their
// closed forms.
#include "models/geometry.h"

#include <gtest/gtest.h>

#include <random>

namespace murk {
namespace {

// A rotation vector of angle `theta` about a random axis.
Eigen::Vector3d RandomVector(std::mt19937_64& rng, double theta) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  return theta * axis;
}

TEST(Geometry, ExpAndLogInvertEachOther) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-6);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d phi = RandomVector(rng, i < 10 ? 1e-9 * i : angle(rng));
    EXPECT_LT((LogQ(ExpQ(phi)) - phi).norm(), 1e-9) << phi.transpose();
    const Eigen::Quaterniond q = ExpQ(phi);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((Exp(phi) - q.toRotationMatrix()).norm(), 1e-12);
    // Exp of the log of any quaternion is that rotation (q and −q alike).
    const Eigen::Quaterniond r = Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_LT((ExpQ(LogQ(r)).toRotationMatrix() - q.toRotationMatrix()).norm(), 1e-9);
  }
}

// Column i of J_r(φ): Log(Exp(φ)ᵀ·Exp(φ + ε·e_i)) / ε, central.
Eigen::Matrix3d NumericRightJacobian(const Eigen::Vector3d& phi) {
  constexpr double eps = 1e-6;
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d d = eps * Eigen::Vector3d::Unit(i);
    const Eigen::Vector3d plus = LogQ(ExpQ(phi).conjugate() * ExpQ(phi + d));
    const Eigen::Vector3d minus = LogQ(ExpQ(phi).conjugate() * ExpQ(phi - d));
    J.col(i) = (plus - minus) / (2.0 * eps);
  }
  return J;
}

TEST(Geometry, TheRightJacobianMatchesFiniteDifferencesNearZeroAndNearPi) {
  std::mt19937_64 rng(11);
  for (const double theta : {0.0, 1e-8, 1e-5, 1e-3, 0.3, 1.0, 2.0, 3.0, M_PI - 1e-3}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d phi = RandomVector(rng, theta);
      const Eigen::Matrix3d J = RightJacobian(phi), Jn = NumericRightJacobian(phi);
      EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-7) << "theta " << theta << "\n" << J << "\n\n" << Jn;
    }
  }
}

TEST(Geometry, SkewIsTheCrossProduct) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d a = RandomVector(rng, 2.0), b = RandomVector(rng, 0.5);
    EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-15);
  }
}

TEST(Geometry, YawTiltAndTheAnglesBetweenRotationsMatchTheirClosedForms) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double yaw = M_PI * u(rng), pitch = 1.4 * u(rng), roll = 1.4 * u(rng);
    const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    EXPECT_NEAR(std::remainder(YawOf(q) - yaw, 2.0 * M_PI), 0.0, 1e-9);  // ZYX: yaw first
    // cos(tilt) = cos(pitch)·cos(roll) for ZYX angles.
    EXPECT_NEAR(std::cos(TiltOf(q)), std::cos(pitch) * std::cos(roll), 1e-12);
    // A yaw changes no tilt; a roll of r tilts by |r|.
    const Eigen::Quaterniond turned = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * q;
    EXPECT_NEAR(TiltBetweenDeg(q, turned), 0.0, 1e-6);
    const double a = 1.5 * u(rng), b = 1.5 * u(rng);  // |a − b| < π: no wrap
    const Eigen::Matrix3d Ra = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_NEAR(RotationBetweenDeg(Ra, Rb), Degrees(std::abs(a - b)), 1e-5);
    EXPECT_NEAR(TiltBetweenDeg(Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Ra)), Degrees(std::abs(a)), 1e-6);
  }
  EXPECT_DOUBLE_EQ(Degrees(M_PI), 180.0);
  EXPECT_DOUBLE_EQ(Radians(90.0), M_PI / 2.0);
  EXPECT_DOUBLE_EQ(Radians(Degrees(0.3)), 0.3);
}

}  // namespace
}  // namespace murk
