#include "estimator/propagation.h"

#include <gtest/gtest.h>

#include "estimator/ekf.h"
#include "models/geometry.h"
#include "jacobian_check.h"

namespace murk::estimator {
namespace {

using testing::ExpectJacobianMatchesFiniteDifference;

// A moving, tilted, biased robot with one landmark per camera.
FilterState MovingState() {
  FilterState x;
  x.p_W = {1.0, -2.0, 1.5};
  x.v_W = {0.8, 0.3, -0.2};
  x.q_W_B = ExpQ(Eigen::Vector3d(0.1, -0.2, 0.7));
  x.b_a = {0.02, -0.01, 0.03};
  x.b_g = {0.001, -0.002, 0.0015};
  x.cameras[0].q_B_C = ExpQ(Eigen::Vector3d(1.2, -1.1, 1.3));
  x.cameras[0].p_B_C = {0.14, 0.03, -0.06};
  x.cameras[1].q_B_C = ExpQ(Eigen::Vector3d(1.1, -1.2, 1.25));
  x.cameras[1].p_B_C = {0.14, -0.03, -0.06};
  x.landmarks.resize(3);
  x.landmarks[0].active = true;
  x.landmarks[0].camera = 0;
  SetBearing(x.landmarks[0], Eigen::Vector3d(0.2, -0.1, 1.0));
  x.landmarks[0].rho = 0.4;
  x.landmarks[2].active = true;
  x.landmarks[2].camera = 1;
  SetBearing(x.landmarks[2], Eigen::Vector3d(-0.3, 0.25, 1.0));
  x.landmarks[2].rho = 0.15;
  return x;
}

const Eigen::Vector3d kOmega(0.3, -0.5, 0.9), kForce(0.4, -0.6, 9.9);

Eigen::MatrixXd DenseF(const FilterState& x, const Transition& t) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(x.dim(), x.dim());
  F.topLeftCorner(kLandmarkStart, kLandmarkStart) = t.F_robot;
  for (std::size_t i = 0; i < x.landmarks.size(); ++i) {
    const int k = LandmarkIndex(static_cast<int>(i));
    if (!x.landmarks[i].active) {
      F.block<3, 3>(k, k).setZero();  // a free slot has no error coordinates
      continue;
    }
    F.block(k, 0, 3, kLandmarkStart) = t.F_landmark_robot[i];
    F.block<3, 3>(k, k) = t.F_landmark[i];
  }
  return F;
}

class PropagationJacobian : public ::testing::TestWithParam<double> {};

TEST_P(PropagationJacobian, TransitionMatchesFiniteDifferences) {
  const double dt = GetParam();
  const FilterState x = MovingState();
  Transition t;
  const FilterState y = Propagate(x, kOmega, kForce, dt, &t);
  const Eigen::MatrixXd F = DenseF(x, t);
  ExpectJacobianMatchesFiniteDifference(
      "F (dt " + std::to_string(dt) + ")",
      [&](const Eigen::VectorXd& d) { return BoxMinus(Propagate(BoxPlus(x, d), kOmega, kForce, dt), y); }, F);
}

TEST_P(PropagationJacobian, NoiseInputsMatchFiniteDifferences) {
  const double dt = GetParam();
  const FilterState x = MovingState();
  Transition t;
  const FilterState y = Propagate(x, kOmega, kForce, dt, &t);
  // White gyro noise n_g adds to ω_m: it acts as −δb_g on every row.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(x.dim(), 3);
  G.block<3, 3>(kTheta, 0) = -t.G_theta_gyro;
  for (int i : {0, 2}) G.block<3, 3>(LandmarkIndex(i), 0) = -t.F_landmark_robot[static_cast<std::size_t>(i)].block<3, 3>(0, kBg);
  ExpectJacobianMatchesFiniteDifference(
      "gyro noise", [&](const Eigen::VectorXd& n) { return BoxMinus(Propagate(x, kOmega + n, kForce, dt), y); }, G);
  Eigen::MatrixXd Ga = Eigen::MatrixXd::Zero(x.dim(), 3);
  Ga.block<3, 3>(kP, 0) = -t.G_p_accel;
  Ga.block<3, 3>(kV, 0) = -t.G_v_accel;
  // ... and moves the landmarks through the mid-interval velocity, as −δb_a.
  for (int i : {0, 2}) Ga.block<3, 3>(LandmarkIndex(i), 0) = -t.F_landmark_robot[static_cast<std::size_t>(i)].block<3, 3>(0, kBa);
  ExpectJacobianMatchesFiniteDifference(
      "accel noise", [&](const Eigen::VectorXd& n) { return BoxMinus(Propagate(x, kOmega, kForce + n, dt), y); }, Ga);
}

INSTANTIATE_TEST_SUITE_P(Steps, PropagationJacobian, ::testing::Values(0.005, 0.05));

TEST(LandmarkMotion, BearingAndInverseDepthDynamicsMatchFiniteDifferences) {
  LandmarkState l;
  l.active = true;
  SetBearing(l, Eigen::Vector3d(0.3, -0.2, 1.0));
  l.rho = 0.5;
  const Eigen::Vector3d w(0.4, -0.7, 0.2), v(0.9, 0.1, 1.3);
  const double dt = 0.03;
  const LandmarkStep s = PropagateLandmark(l, w, v, dt);
  auto diff = [&](const LandmarkState& a) {
    Eigen::Vector3d d;
    d.head<2>() = BearingMinus(a.bearing(), s.next);
    d(2) = a.rho - s.next.rho;
    return Eigen::VectorXd(d);
  };
  ExpectJacobianMatchesFiniteDifference(
      "landmark", [&](const Eigen::VectorXd& d) {
        LandmarkState p = l;
        p.q_mu = ExpQ(l.Tangent() * d.head<2>()) * l.q_mu;
        p.rho += d(2);
        return diff(PropagateLandmark(p, w, v, dt).next);
      }, s.d_landmark);
  ExpectJacobianMatchesFiniteDifference(
      "omega_C", [&](const Eigen::VectorXd& d) { return diff(PropagateLandmark(l, w + d, v, dt).next); }, s.d_omega_C);
  ExpectJacobianMatchesFiniteDifference(
      "v_C", [&](const Eigen::VectorXd& d) { return diff(PropagateLandmark(l, w, v + d, dt).next); }, s.d_v_C);
}

TEST(LandmarkMotion, PointMovesAsTheRigidMotionSays) {
  // A point 2 m ahead; the camera moves 0.1 m forward: it is 1.9 m ahead.
  LandmarkState l;
  l.active = true;
  l.rho = 0.5;
  const LandmarkStep s = PropagateLandmark(l, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.0), 0.1);
  EXPECT_NEAR(1.0 / s.next.rho, 1.9, 1e-12);
  // At infinity (ρ = 0) translation does nothing; a yaw rotates the bearing.
  l.rho = 0.0;
  const LandmarkStep r = PropagateLandmark(l, Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d(5, 0, 0), 0.5);
  EXPECT_NEAR(r.next.rho, 0.0, 1e-15);
  EXPECT_NEAR(std::acos(r.next.bearing().z()), 0.1, 1e-12);
}

TEST(CameraMotion, ExtrinsicAndRobotJacobiansMatchFiniteDifferences) {
  const FilterState x = MovingState();
  for (int c = 0; c < kCameras; ++c) {
    const Eigen::Vector3d w = kOmega - x.b_g;
    const CameraMotion m = CameraMotionOf(x, c, w);
    auto motion = [&](const Eigen::VectorXd& d27, bool rate) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(x.dim());
      d.head(kLandmarkStart) = d27;
      const FilterState p = BoxPlus(x, d);
      const CameraMotion mp = CameraMotionOf(p, c, kOmega - p.b_g);
      return Eigen::VectorXd(rate ? mp.omega_C - m.omega_C : mp.v_C - m.v_C);
    };
    ExpectJacobianMatchesFiniteDifference(
        "v_C of camera " + std::to_string(c), [&](const Eigen::VectorXd& d) { return motion(d, false); }, m.d_v_C);
    ExpectJacobianMatchesFiniteDifference(
        "omega_C of camera " + std::to_string(c), [&](const Eigen::VectorXd& d) { return motion(d, true); },
        m.d_omega_C);
  }
}

TEST(PatchLocation, PixelJacobianMatchesFiniteDifferences) {
  const CameraModel model(CameraIntrinsics{640, 512, 765.0, 760.0, 319.5, 255.5, -0.05, 0.01, 0.001, -0.002});
  LandmarkState l;
  l.active = true;
  SetBearing(l, Eigen::Vector3d(0.2, -0.15, 1.0));
  Eigen::Vector2d uv;
  Eigen::Matrix2d J;
  ASSERT_TRUE(ProjectLandmark(model, l, &uv, &J));
  ExpectJacobianMatchesFiniteDifference(
      "du/dmu", [&](const Eigen::VectorXd& d) {
        LandmarkState p = l;
        p.q_mu = ExpQ(l.Tangent() * d) * l.q_mu;
        Eigen::Vector2d q;
        EXPECT_TRUE(ProjectLandmark(model, p, &q));
        return Eigen::VectorXd(q - uv);
      }, J, 1e-7, 1e-5);
}

// The warp of a patch: the neighbours of the landmark's pixel in the
// extraction camera C0, at the landmark's distance from C0, seen from a
// camera C moved and turned since.
TEST(PatchWarp, MatchesFiniteDifferencesOfTheNeighbouringRays) {
  const CameraModel model(CameraIntrinsics{640, 512, 765.0, 760.0, 319.5, 255.5, -0.05, 0.01, 0.001, -0.002});
  const Eigen::Matrix3d R_C0_C = Exp(Eigen::Vector3d(0.05, -0.2, 0.1));
  const Eigen::Vector3d p_C0_C(0.3, -0.1, 0.8);  // moved 0.8 m toward the point
  const Eigen::Vector3d p_C(0.4, -0.3, 2.5);
  Eigen::Matrix2d W;
  ASSERT_TRUE(PatchWarp(model, p_C, R_C0_C, p_C0_C, &W));
  const Eigen::Vector3d p0 = R_C0_C * p_C + p_C0_C;
  Eigen::Vector2d u0, u;
  model.Project(p0, &u0);
  model.Project(p_C, &u);
  ExpectJacobianMatchesFiniteDifference(
      "du/ddelta", [&](const Eigen::VectorXd& d) {
        const Eigen::Vector3d X = p0.norm() * model.Unproject(u0 + d);
        Eigen::Vector2d q;
        model.Project(R_C0_C.transpose() * (X - p_C0_C), &q);
        return Eigen::VectorXd(q - u);
      }, W, 1e-4, 1e-6);
  // Nearer than at extraction: the patch is seen larger.
  EXPECT_GT(W.determinant(), 1.2);
  // Not moved: no warp.
  ASSERT_TRUE(PatchWarp(model, p_C, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), &W));
  EXPECT_LT((W - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(StateBoxPlus, MinusUndoesPlus) {
  const FilterState x = MovingState();
  Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(x.dim(), -0.05, 0.07);
  for (int k : {3, 4, 5}) d(LandmarkIndex(1) + k - 3) = 0.0;  // the free slot
  EXPECT_LT((BoxMinus(BoxPlus(x, d), x) - d).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CovariancePropagation, StructuredProductEqualsTheDenseOne) {
  const FilterState x = MovingState();
  Transition t;
  Propagate(x, kOmega, kForce, 0.005, &t);
  const int D = x.dim();
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(D, D);
  Eigen::MatrixXd P = A * A.transpose();
  P.middleRows<3>(LandmarkIndex(1)).setZero();
  P.middleCols<3>(LandmarkIndex(1)).setZero();
  ProcessNoise noise;
  noise.extrinsic_rotation_rad_rts = noise.extrinsic_translation_m_rts = 1e-3;
  Eigen::MatrixXd P0 = P;
  PropagateCovariance(P, x, t, noise, {true, false});
  // Q alone: propagate a zero covariance.
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(D, D);
  PropagateCovariance(Q, x, t, noise, {true, false});
  const Eigen::MatrixXd F = DenseF(x, t);
  const Eigen::MatrixXd dense = F * P0 * F.transpose() + Q;
  EXPECT_LT((P - dense).cwiseAbs().maxCoeff(), 1e-9 * P0.cwiseAbs().maxCoeff());
  // Above each landmark's diagonal block its columns mirror its rows, bit for bit.
  for (std::size_t i = 0; i < x.landmarks.size(); ++i) {
    const int k = LandmarkIndex(static_cast<int>(i));
    EXPECT_TRUE((P.block(0, k, k, 3).array() == P.block(k, 0, 3, k).transpose().array()).all()) << "slot " << i;
  }
  // Q: the gyro's noise couples attitude and landmarks, frozen extrinsics get none.
  EXPECT_GT(Q.block(kTheta, LandmarkIndex(0), 3, 3).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(Q.block(CameraIndex(1), CameraIndex(1), 6, 6).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(Q.block(CameraIndex(0), CameraIndex(0), 6, 6).cwiseAbs().maxCoeff(), 0.0);
}

TEST(CovariancePropagation, AReusedWorkspaceGivesTheSameBits) {
  const FilterState x = MovingState();
  Transition t;
  Propagate(x, kOmega, kForce, 0.005, &t);
  const int D = x.dim();
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(D, D);
  Eigen::MatrixXd P = A * A.transpose();
  P.middleRows<3>(LandmarkIndex(1)).setZero();
  P.middleCols<3>(LandmarkIndex(1)).setZero();
  const ProcessNoise noise;
  Eigen::MatrixXd fresh = P, reused = P;
  Eigen::MatrixXd workspace = Eigen::MatrixXd::Constant(D, D, 7.0);  // left over from another step
  PropagateCovariance(fresh, x, t, noise, {true, true});
  PropagateCovariance(reused, x, t, noise, {true, true}, &workspace);
  EXPECT_TRUE((fresh.array() == reused.array()).all());
  EXPECT_EQ(reused.middleCols<3>(LandmarkIndex(1)).cwiseAbs().maxCoeff(), 0.0);  // the free slot stays free
}

}  // namespace
}  // namespace murk::estimator

namespace murk::estimator {
namespace {

// The bearing of a world point P from camera c of a robot in state x.
Eigen::Vector3d PointInCamera(const FilterState& x, int c, const Eigen::Vector3d& P_W) {
  const Eigen::Vector3d p_B = x.q_W_B.conjugate() * (P_W - x.p_W);
  return x.cameras[c].q_B_C.conjugate() * (p_B - x.cameras[c].p_B_C);
}

TEST(Propagation, LandmarksFollowTheWorldGeometryOfAFlight) {
  // A robot turning and accelerating for 1 s (200 steps); a world point's
  // landmark, propagated, stays where geometry puts it.
  FilterState x = MovingState();
  x.b_a.setZero();
  x.b_g.setZero();
  const Eigen::Vector3d P_W = x.p_W + x.q_W_B * (x.cameras[0].p_B_C + x.cameras[0].q_B_C * Eigen::Vector3d(0.5, -0.3, 3.0));
  const Eigen::Vector3d p_C = PointInCamera(x, 0, P_W);
  SetBearing(x.landmarks[0], p_C.normalized());
  x.landmarks[0].rho = 1.0 / p_C.norm();
  const Eigen::Vector3d omega(0.2, -0.1, 0.4), a_W(0.5, -0.2, 0.3);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d f = x.q_W_B.conjugate() * (a_W - Eigen::Vector3d(0, 0, -kGravity_m_s2));
    x = Propagate(x, omega, f, 0.005);
  }
  const Eigen::Vector3d expected = PointInCamera(x, 0, P_W);
  EXPECT_LT((x.landmarks[0].bearing() - expected.normalized()).norm(), 1e-3);  // O(dt) discretisation
  EXPECT_NEAR(1.0 / x.landmarks[0].rho, expected.norm(), 5e-3);
}

}  // namespace
}  // namespace murk::estimator
