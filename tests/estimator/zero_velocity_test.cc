// The standstill detector on synthetic inputs (still, and a constant-velocity
// cruise whose IMU alone reads as still), and the zero-velocity update's
// effect on the mean and the covariance.
#include "estimator/zero_velocity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace murk::estimator {
namespace {

constexpr double kFrameS = 0.05;  // 20 Hz frames
constexpr double kImuDt = 0.005;  // 200 Hz IMU
constexpr double kFocalPx = 455.0;
const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// The IMU of a vehicle without rotation or acceleration (at rest or at
// constant velocity): gravity, the gyro bias and white noise.
ImuWindow StillImu(std::mt19937_64& rng, const Eigen::Vector3d& b_g) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double sg = 1.7e-4 / std::sqrt(kImuDt), sa = 2.0e-3 / std::sqrt(kImuDt);  // EuRoC's ADIS16448
  ImuWindow w;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector3d omega = b_g + sg * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d f = Eigen::Vector3d(0, 0, 9.81) + sa * Eigen::Vector3d(n(rng), n(rng), n(rng));
    w.Add(omega, f, kImuDt);
  }
  return w;
}

// Twelve points 3–6 m ahead of a camera at x_C = `x_m` along its x axis,
// pinhole-projected, plus 0.03 px of tracking noise.
std::vector<LandmarkPixel> Pixels(double x_m, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.03);
  std::vector<LandmarkPixel> out;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d p(std::sin(1.3 * i) * 2.0 - x_m, std::cos(0.7 * i) * 1.5, 3.0 + 0.25 * i);
    out.push_back({i, Eigen::Vector2d(376 + kFocalPx * p.x() / p.z() + n(rng), 240 + kFocalPx * p.y() / p.z() + n(rng))});
  }
  return out;
}

TEST(MedianPixelMotion, MatchesByIdAndTakesTheMedian) {
  const std::vector<LandmarkPixel> a = {{1, {0, 0}}, {2, {10, 10}}, {3, {5, 5}}, {7, {0, 0}}};
  const std::vector<LandmarkPixel> b = {{3, {5, 6}}, {1, {3, 4}}, {2, {10, 10}}, {9, {50, 50}}};
  int common = 0;
  EXPECT_DOUBLE_EQ(MedianPixelMotion(a, b, &common), 1.0);  // motions 0, 1, 5
  EXPECT_EQ(common, 3);
  EXPECT_DOUBLE_EQ(MedianPixelMotion(a, {{1, {3, 4}}, {7, {0, 1}}}, &common), 3.0);  // even: (1 + 5)/2
  EXPECT_DOUBLE_EQ(MedianPixelMotion({}, b, &common), 0.0);
  EXPECT_EQ(common, 0);
}

TEST(ImuWindow, MeasuresTheMeanRateAndTheSpread) {
  ImuWindow w;
  w.Add(Eigen::Vector3d(0.01, 0.02, 0), Eigen::Vector3d(0, 0, 9.0), 0.005);
  w.Add(Eigen::Vector3d(0.01, -0.04, 0), Eigen::Vector3d(0, 0, 11.0), 0.005);
  EXPECT_EQ(w.samples(), 2);
  EXPECT_DOUBLE_EQ(w.duration_s(), 0.01);
  EXPECT_TRUE(w.mean_omega_rad_s().isApprox(Eigen::Vector3d(0.01, -0.01, 0)));
  EXPECT_NEAR(w.accel_std_m_s2(), std::sqrt(2.0), 1e-12);  // the sample std of 9 and 11
}

TEST(ZeroVelocityDetector, FiresAfterMinFramesStillAndStopsWhenTheImageMoves) {
  ZeroVelocityParams params;
  ZeroVelocityDetector detector(params);
  std::mt19937_64 rng(1);
  const Eigen::Vector3d b_g(0.002, -0.001, 0.0005);
  for (int k = 0; k <= params.min_frames; ++k) {
    EXPECT_FALSE(detector.stationary()) << k;  // min_frames still frames after the first
    const StillnessEvidence e = detector.AddFrame(0, Pixels(0.0, rng), StillImu(rng, b_g), b_g);
    EXPECT_EQ(e.still, k > 0) << k;  // the first frame has nothing to compare with
    if (k > 0) {
      EXPECT_LT(e.pixel_motion_px, 0.1);  // the tracking noise
    }
  }
  EXPECT_TRUE(detector.stationary());
  // The vehicle starts moving: 0.5 m/s, 25 mm a frame, ≈ 2.6 px.
  detector.AddFrame(0, Pixels(0.025, rng), StillImu(rng, b_g), b_g);
  EXPECT_FALSE(detector.stationary());
}

TEST(ZeroVelocityDetector, DoesNotFireAtConstantVelocityThoughTheImuReadsStill) {
  ZeroVelocityParams params;
  ZeroVelocityDetector detector(params);
  std::mt19937_64 rng(2);
  for (const double speed_m_s : {0.3, 0.5, 1.0}) {
    detector.Restart();
    for (int k = 0; k < 20; ++k) {
      const StillnessEvidence e =
          detector.AddFrame(0, Pixels(speed_m_s * kFrameS * k, rng), StillImu(rng, kZero), kZero);
      EXPECT_LE(e.rate_rad_s, params.max_rate_rad_s);  // the IMU alone: still
      EXPECT_LE(e.accel_std_m_s2, params.max_accel_std_m_s2);
      if (k > 0) {
        EXPECT_GT(e.pixel_motion_px, params.max_pixel_motion_px) << speed_m_s;
      }
      EXPECT_FALSE(detector.stationary()) << speed_m_s << " m/s, frame " << k;
    }
  }
}

TEST(ZeroVelocityDetector, ARotatingOrShakenImuIsNotStill) {
  ZeroVelocityParams params;
  ZeroVelocityDetector detector(params);
  std::mt19937_64 rng(3);
  detector.AddFrame(0, Pixels(0.0, rng), StillImu(rng, kZero), kZero);
  // Still pixels, but the gyro turns at 0.1 rad/s (or its bias is that far off).
  EXPECT_FALSE(detector.AddFrame(0, Pixels(0.0, rng), StillImu(rng, Eigen::Vector3d(0, 0, 0.1)), kZero).still);
  ImuWindow shaken = StillImu(rng, kZero);
  for (int k = 0; k < 3; ++k) shaken.Add(kZero, Eigen::Vector3d(0, 0, 9.81 + 4.0 * params.max_accel_std_m_s2), kImuDt);
  EXPECT_GT(shaken.accel_std_m_s2(), params.max_accel_std_m_s2);
  EXPECT_FALSE(detector.AddFrame(0, Pixels(0.0, rng), shaken, kZero).still);
  // Too few landmarks in both frames: no evidence.
  std::vector<LandmarkPixel> few = Pixels(0.0, rng);
  few.resize(2);
  detector.AddFrame(0, few, StillImu(rng, kZero), kZero);
  EXPECT_FALSE(detector.AddFrame(0, few, StillImu(rng, kZero), kZero).still);
}

TEST(ZeroVelocityUpdate, DrivesTheVelocityToZeroAndTheGyroBiasToTheMeanRate) {
  FilterState x;
  x.landmarks.assign(2, LandmarkState{});
  x.v_W = Eigen::Vector3d(0.3, -0.2, 0.1);
  x.b_g = Eigen::Vector3d(0.004, 0.0, -0.002);
  // A prior with velocity correlated with position (as integration leaves it).
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(x.dim(), x.dim()) * 1e-4;
  P.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * 0.04;
  P.block<3, 3>(kP, kP) = Eigen::Matrix3d::Identity() * 0.01;
  P.block<3, 3>(kP, kV) = P.block<3, 3>(kV, kP) = Eigen::Matrix3d::Identity() * 0.015;
  P.block<3, 3>(kBg, kBg) = Eigen::Matrix3d::Identity() * 4e-6;
  const Eigen::MatrixXd P0 = P;
  const Eigen::Vector3d p0 = x.p_W;
  std::mt19937_64 rng(4);
  const Eigen::Vector3d true_b_g(0.001, 0.0005, 0.0);
  ZeroVelocityParams params;
  ImuWindow w = StillImu(rng, true_b_g);
  ZeroVelocityUpdate(params, 1.7e-4, w, x, P);
  // One update: v to within σ_v of 0 (prior 0.2 m/s), P_vv and P_bg shrink,
  // and the position follows the velocity through their correlation.
  EXPECT_LT(x.v_W.norm(), 3 * params.velocity_sigma_m_s);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(P(kV + i, kV + i), 0.01 * P0(kV + i, kV + i));
    EXPECT_LT(P(kBg + i, kBg + i), P0(kBg + i, kBg + i));
    EXPECT_LT(P(kP + i, kP + i), P0(kP + i, kP + i));
  }
  EXPECT_GT((x.p_W - p0).norm(), 0.1);  // δp = P_pv·P_vv⁻¹·δv: −0.375·v̂
  EXPECT_TRUE((P - P.transpose()).isZero(0.0));
  // Held still for 4 s (80 frames): the gyro bias converges to the truth.
  for (int k = 0; k < 80; ++k) {
    w = StillImu(rng, true_b_g);
    ZeroVelocityUpdate(params, 1.7e-4, w, x, P);
  }
  EXPECT_LT((x.b_g - true_b_g).norm(), 3e-4);
  EXPECT_LT(x.v_W.norm(), 1e-3);
  EXPECT_GT(P.diagonal().minCoeff(), 0.0);
}

TEST(ZeroVelocityUpdate, WithoutTheRateItLeavesTheGyroBias) {
  FilterState x;
  x.landmarks.assign(1, LandmarkState{});
  x.v_W = Eigen::Vector3d(0.1, 0, 0);
  x.b_g = Eigen::Vector3d(0.004, 0, 0);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(x.dim(), x.dim()) * 1e-4;
  P.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * 0.04;
  ZeroVelocityParams params;
  params.update_gyro_bias = false;
  std::mt19937_64 rng(5);
  ZeroVelocityUpdate(params, 1.7e-4, StillImu(rng, kZero), x, P);
  EXPECT_EQ(x.b_g, Eigen::Vector3d(0.004, 0, 0));
  EXPECT_DOUBLE_EQ(P(kBg, kBg), 1e-4);
  EXPECT_LT(x.v_W.norm(), 0.01);
}

}  // namespace
}  // namespace murk::estimator
