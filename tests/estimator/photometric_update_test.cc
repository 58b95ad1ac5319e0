// The photometric update's measurement Jacobian: the landmark's pixel
// u = π(μ̂ ⊞ δμ) − u̇·δt_d on its bearing error δμ and on the camera's time
// offset error δt_d, and H = A·∂u/∂(δμ, δt_d), the Jacobian of the patch's
// reduced measurement b, all against finite differences.
#include "estimator/photometric_update.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimator/propagation.h"
#include "models/geometry.h"
#include "jacobian_check.h"

namespace murk::estimator {
namespace {

using testing::ExpectJacobianMatchesFiniteDifference;

const CameraModel kModel(CameraIntrinsics{640, 512, 765.0, 760.0, 319.5, 255.5, -0.05, 0.01, 0.001, -0.002});

// A smooth 14-bit scene (wavelengths ≥ 80 px), so that the bilinear image
// between samples has the slope the patch's central differences say.
cv::Mat SmoothImage() {
  cv::Mat m(512, 640, CV_16U);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::lround(
          8000.0 + 2500.0 * std::sin(2 * M_PI * x / 100.0 + 0.3) * std::sin(2 * M_PI * y / 80.0 + 1.1) +
          1500.0 * std::cos(2 * M_PI * (x - 0.6 * y) / 120.0)));
  return m;
}

// The landmark whose pixel is u0 (a multiple of 4: every patch sample of
// levels 1 and 2 falls on a pixel-cell centre, where the bilinear slope is
// the central difference to second order).
LandmarkState LandmarkAt(const Eigen::Vector2d& u0) {
  LandmarkState l;
  l.active = true;
  SetBearing(l, kModel.Unproject(u0));
  l.rho = 0.4;
  return l;
}

LandmarkState Perturbed(const LandmarkState& l, const Eigen::VectorXd& d) {
  LandmarkState p = l;
  p.q_mu = ExpQ(l.Tangent() * d.head<2>()) * l.q_mu;
  return p;
}

TEST(PhotometricMeasurement, PixelJacobianOnTheBearingErrorMatchesFiniteDifferences) {
  const cv::Mat image = SmoothImage();
  const ImagePyramid pyramid(image, 3, 1);
  const PatchParams params;
  const LandmarkState l = LandmarkAt({300.0, 232.0});
  MultilevelPatch patch;
  ASSERT_TRUE(ExtractPatch(pyramid, {300.0, 232.0}, params, &patch));
  PhotometricMeasurement m;
  const OffsetMotion still(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d::Zero(), still, pyramid, patch,
                              Eigen::Matrix2d::Identity(), params, 1e9, &m));
  ExpectJacobianMatchesFiniteDifference(
      "du/d(delta mu)",
      [&](const Eigen::VectorXd& d) {
        Eigen::Vector2d u;
        EXPECT_TRUE(ProjectLandmark(kModel, Perturbed(l, d), &u));
        return Eigen::VectorXd(u - m.uv);
      },
      m.d_uv.leftCols<2>(), 1e-7, 1e-5);
  // The iterate's own pixel: μ̂ ⊞ δμ through MeasureLandmark is the same map.
  PhotometricMeasurement at;
  const Eigen::Vector3d d(2e-3, -1e-3, 0.0);
  ASSERT_TRUE(MeasureLandmark(kModel, l, d, still, pyramid, patch, Eigen::Matrix2d::Identity(),
                              params, 1e9, &at));
  Eigen::Vector2d u;
  ASSERT_TRUE(ProjectLandmark(kModel, Perturbed(l, d), &u));
  EXPECT_LT((at.uv - u).norm(), 1e-9);
}

// The time offset: the true exposure is δt_d before t̂, where the landmark
// was where propagating it by −δt_d puts it, so ∂u/∂δt_d = −u̇ must be the
// derivative of π(PropagateLandmark(l, ω_C, v_C, −δt_d)).
TEST(PhotometricMeasurement, TimeOffsetColumnIsMinusThePixelVelocityOfThePropagatedLandmark) {
  LandmarkState l = LandmarkAt({300.0, 232.0});
  const Eigen::Vector3d omega_C(0.4, -0.7, 0.25), v_C(0.9, -0.3, 1.2);
  for (const double rho : {0.0, 0.4, 2.0}) {
    l.rho = rho;
    const Eigen::Vector2d u_dot = PixelVelocity(kModel, l, omega_C, v_C);
    Eigen::Vector2d u0;
    ASSERT_TRUE(ProjectLandmark(kModel, l, &u0));
    ExpectJacobianMatchesFiniteDifference(
        "du/d(delta t_d) at rho " + std::to_string(rho),
        [&](const Eigen::VectorXd& d) {
          Eigen::Vector2d u;
          EXPECT_TRUE(ProjectLandmark(kModel, PropagateLandmark(l, omega_C, v_C, -d(0)).next, &u));
          return Eigen::VectorXd(u - u0);
        },
        Eigen::MatrixXd(-u_dot), 1e-6, 1e-6);
    // MeasureLandmark's pixel at δt_d is the landmark propagated by −δt_d,
    // and its column is −u̇ there: at δt_d = 0, −u̇ itself.
    const cv::Mat image = SmoothImage();
    const ImagePyramid pyramid(image, 3, 1);
    MultilevelPatch patch;
    ASSERT_TRUE(ExtractPatch(pyramid, u0, PatchParams{}, &patch));
    const OffsetMotion motion(omega_C, v_C);
    PhotometricMeasurement m;
    ASSERT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d::Zero(), motion, pyramid, patch,
                                Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &m));
    EXPECT_LT((m.uv - u0).norm(), 1e-9);
    EXPECT_LT((m.d_uv.col(2) + u_dot).norm(), 1e-9);
    ASSERT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d(0.0, 0.0, 0.01), motion, pyramid, patch,
                                Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &m));
    const LandmarkState exposed = PropagateLandmark(l, omega_C, v_C, -0.01).next;
    Eigen::Vector2d u_exposed;
    ASSERT_TRUE(ProjectLandmark(kModel, exposed, &u_exposed));
    EXPECT_LT((m.uv - u_exposed).norm(), 1e-9);
    EXPECT_LT((m.d_uv.col(2) + PixelVelocity(kModel, exposed, omega_C, v_C)).norm(), 1e-9);
  }
}

// A camera that starts to turn: rates held on the IMU's 5-ms intervals
// around t̂ (RateHistory).  Carrying a landmark back over an offset walks
// those intervals (the composition of PropagateLandmark over each piece,
// the end rates held beyond them), its Jacobian on (δμ, δρ) is the
// carry's derivative, and the measurement's offset column is the
// derivative of the exposed pixel: −u̇ at the exposure, with the rate
// there — not the rate at t̂, 0.6 rad/s against 0.05 (the turn began at
// −10 ms).
TEST(OffsetMotion, CarriesALandmarkThroughTheRatesAroundTheImage) {
  RateHistory h;
  for (int k = -8; k <= 4; ++k) h.bounds_s.push_back(0.005 * k);
  for (int k = 0; k < 12; ++k) h.omega_B.push_back(Eigen::Vector3d(0.02, -0.3 * std::max(0, k - 5), 0.01 * k));
  FilterState x;  // camera 0 mounted with the identity, the vehicle at rest: ω_C = ω_B, v_C = 0 ...
  x.v_W = Eigen::Vector3d(0.3, 0.0, 0.1);  // ... but for this velocity
  const OffsetMotion motion(x, 0, h, Eigen::Vector3d::Zero());
  EXPECT_LT((motion.RateAt(-0.0375) - h.omega_B[0]).norm(), 1e-15);   // (−40, −35] ms
  EXPECT_LT((motion.RateAt(-0.004) - h.omega_B[7]).norm(), 1e-15);    // (−5, 0] ms
  EXPECT_LT((motion.RateAt(0.0) - h.omega_B[7]).norm(), 1e-15);
  EXPECT_LT((motion.RateAt(-0.1) - h.omega_B[0]).norm(), 1e-15);      // held before the first
  EXPECT_LT((motion.RateAt(0.1) - h.omega_B[11]).norm(), 1e-15);      // and after the last

  const LandmarkState l = LandmarkAt({300.0, 232.0});
  const double s = -0.0123;  // back across the intervals (−5, 0], (−10, −5] and into (−15, −10]
  LandmarkState by_hand = PropagateLandmark(l, h.omega_B[7], motion.v_C(), -0.005).next;
  by_hand = PropagateLandmark(by_hand, h.omega_B[6], motion.v_C(), -0.005).next;
  by_hand = PropagateLandmark(by_hand, h.omega_B[5], motion.v_C(), -0.0023).next;
  const LandmarkStep carried = motion.Carry(l, s);
  EXPECT_LT((carried.next.bearing() - by_hand.bearing()).norm(), 1e-12);
  EXPECT_NEAR(carried.next.rho, by_hand.rho, 1e-12);
  EXPECT_EQ((motion.Carry(l, 0.0).next.bearing() - l.bearing()).norm(), 0.0);
  EXPECT_EQ((motion.Carry(l, NAN).next.bearing() - l.bearing()).norm(), 0.0);  // returns, unmoved
  // Forward, beyond the last bound, the last rate holds.
  LandmarkState fwd = l;
  for (int k = 8; k < 11; ++k) fwd = PropagateLandmark(fwd, h.omega_B[k], motion.v_C(), 0.005).next;
  fwd = PropagateLandmark(fwd, h.omega_B[11], motion.v_C(), 0.015).next;  // (15, 20] and beyond: one step
  EXPECT_LT((motion.Carry(l, 0.03).next.bearing() - fwd.bearing()).norm(), 1e-12);

  ExpectJacobianMatchesFiniteDifference(
      "carry on (delta mu, delta rho)",
      [&](const Eigen::VectorXd& d) {
        LandmarkState p = Perturbed(l, d);
        p.rho += d(2);
        const LandmarkState c = motion.Carry(p, s).next;
        Eigen::VectorXd out(3);
        out.head<2>() = carried.next.Tangent().transpose() * LogQ(c.q_mu * carried.next.q_mu.conjugate());
        out(2) = c.rho - carried.next.rho;
        return out;
      },
      Eigen::MatrixXd(carried.d_landmark), 1e-7, 1e-5);

  const cv::Mat image = SmoothImage();
  const ImagePyramid pyramid(image, 3, 1);
  MultilevelPatch patch;
  ASSERT_TRUE(ExtractPatch(pyramid, {300.0, 232.0}, PatchParams{}, &patch));
  PhotometricMeasurement m;
  ASSERT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d(0.0, 0.0, -s), motion, pyramid, patch,
                              Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &m));
  ExpectJacobianMatchesFiniteDifference(
      "exposed pixel on delta t_d",
      [&](const Eigen::VectorXd& d) {
        PhotometricMeasurement p;
        EXPECT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d(0.0, 0.0, -s + d(0)), motion, pyramid, patch,
                                    Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &p));
        return Eigen::VectorXd(p.uv - m.uv);
      },
      Eigen::MatrixXd(m.d_uv.col(2)), 1e-6, 1e-4);
  ExpectJacobianMatchesFiniteDifference(
      "exposed pixel on delta mu",
      [&](const Eigen::VectorXd& d) {
        PhotometricMeasurement p;
        EXPECT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d(d(0), d(1), -s), motion, pyramid, patch,
                                    Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &p));
        return Eigen::VectorXd(p.uv - m.uv);
      },
      Eigen::MatrixXd(m.d_uv.leftCols<2>()), 1e-7, 1e-4);
  PhotometricMeasurement refused;  // an iterate from a non-finite covariance is refused, not measured
  EXPECT_FALSE(MeasureLandmark(kModel, l, Eigen::Vector3d(0.0, 0.0, NAN), motion, pyramid, patch,
                               Eigen::Matrix2d::Identity(), PatchParams{}, 1e9, &refused));
  const Eigen::Vector2d u_dot_now = PixelVelocity(kModel, l, motion.RateAt(0.0), motion.v_C());
  EXPECT_GT(u_dot_now.norm(), 3.0 * m.d_uv.col(2).norm());
}

// b(δ) = Q₁ᵀ·I(u(δ) + d_j), δ = (δμ, δt_d): with unit Huber weights and the view
// unchanged, Q₁ (from the template's gradients and the affine model) does
// not move with δ, so H = A·∂u/∂δ must be b's derivative.  The template's
// gradients are central differences of the pyramid and the finite
// difference sees the bilinear slope: both are the image's derivative to
// second order in its frequency (k ≤ 2π/20 per level-2 pixel here: k²/6 of
// relative error, 1.6 %; measured: 2.0 %), hence the 3 % tolerance.
TEST(PhotometricMeasurement, ReducedPatchJacobianIsAOfTheBearingPixelJacobian) {
  const cv::Mat image = SmoothImage();
  const PatchParams params;
  const ImagePyramid pyramid(image, params.last_level + 1, params.first_level);
  for (const Eigen::Vector2d& u0 : {Eigen::Vector2d(300.0, 232.0), Eigen::Vector2d(140.0, 400.0)}) {
    const LandmarkState l = LandmarkAt(u0);
    MultilevelPatch patch;
    ASSERT_TRUE(ExtractPatch(pyramid, u0, params, &patch));
    // A rate of ≈ 0.08 rad/s, ≈ 60 px/s: δt_d moves the pixel as δμ does.
    const OffsetMotion u_dot(Eigen::Vector3d(0.05, 0.06, 0.02), Eigen::Vector3d(0.1, 0.0, 0.05));
    PhotometricMeasurement m;
    ASSERT_TRUE(MeasureLandmark(kModel, l, Eigen::Vector3d::Zero(), u_dot, pyramid, patch,
                                Eigen::Matrix2d::Identity(), params, 1e9, &m));
    ASSERT_TRUE(m.lin.valid);
    EXPECT_NEAR(m.lin.gain, 1.0, 1e-6);
    EXPECT_LT(m.lin.b.norm(), 1e-3 * m.lin.A.norm()) << "the patch was cut here: no residual";
    EXPECT_LT((m.H - m.lin.A * m.d_uv).cwiseAbs().maxCoeff(), 1e-9 * m.H.norm());
    // δt_d scaled to ms so that its column is of the bearing's size.
    Eigen::MatrixXd H = m.H;
    H.col(2) *= 1e-3;
    ExpectJacobianMatchesFiniteDifference(
        "db/d(delta mu, delta t_d [ms])",
        [&](const Eigen::VectorXd& d) {
          PhotometricMeasurement p;
          const Eigen::Vector3d delta(d(0), d(1), 1e-3 * d(2));
          EXPECT_TRUE(MeasureLandmark(kModel, l, delta, u_dot, pyramid, patch, Eigen::Matrix2d::Identity(), params,
                                      1e9, &p));
          return Eigen::VectorXd(p.lin.b - m.lin.b);
        },
        H, 1e-4, 0.03);
  }
}

}  // namespace
}  // namespace murk::estimator
