// calibration/imu_calibration: the gyro's integral against closed
// forms, and a synthetic camera–IMU calibration (a rig turning about all
// three axes, a gyro with bias and noise, camera orientations with noise,
// known R_B_C and time offset) that must come back within tight bounds;
// data that cannot determine the calibration is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "models/geometry.h"
#include "models/params.h"
#include "calibration/imu_calibration.h"

namespace murk::calibration {
namespace {

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

std::vector<ImuSample> GyroSamples(double rate_hz, double duration_s, const std::function<Eigen::Vector3d(double)>& omega) {
  std::vector<ImuSample> imu;
  for (int i = 0; i <= static_cast<int>(duration_s * rate_hz); ++i) {
    const double t = i / rate_hz;
    imu.push_back({static_cast<std::int64_t>(std::llround(t * 1e9)), omega(t), Eigen::Vector3d::Zero()});
  }
  return imu;
}

TEST(IntegrateGyro, ConstantRateIsOneExponential) {
  const Eigen::Vector3d w(0.3, -0.7, 1.1), bias(0.01, 0.02, -0.03);
  const std::vector<ImuSample> imu = GyroSamples(200.0, 2.0, [&](double) { return w; });
  // Over [0.1234, 1.5678] s, ends between samples.
  const Eigen::Quaterniond q = IntegrateGyro(imu, 0, 0.1234, 1.5678, bias);
  EXPECT_LT(AngleBetween(q, ExpQ((w - bias) * (1.5678 - 0.1234))), 1e-12);
}

TEST(IntegrateGyro, FixedAxisRateIntegratesItsAngle) {
  // ω(t) = axis·(1 + t²) about a fixed axis: the angle is ∫ = t + t³/3 (the
  // gyro's linear interpolation errs by O(h²)).
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  const std::vector<ImuSample> imu = GyroSamples(1000.0, 2.0, [&](double t) { return axis * (1 + t * t); });
  const double a = 0.2, b = 1.7;
  const Eigen::Quaterniond q = IntegrateGyro(imu, 0, a, b, Eigen::Vector3d::Zero());
  const double angle = (b + b * b * b / 3) - (a + a * a * a / 3);
  EXPECT_LT(AngleBetween(q, ExpQ(axis * angle)), 1e-6);
}

// A rig turning about all three axes: ω_B(t) a sum of sinusoids; the truth
// R_W_B(t) integrated at 20 kHz.
struct Synthetic {
  Eigen::Matrix3d R_B_C;
  double t_d{0.0};
  Eigen::Vector3d bias{0.004, -0.002, 0.003};
  std::vector<ImuSample> imu;
  std::vector<CameraOrientation> camera;
};

Eigen::Vector3d RigRate(double t) {
  return {0.9 * std::sin(2.1 * t) + 0.3 * std::sin(5.3 * t), 0.7 * std::cos(1.7 * t + 0.4) + 0.2 * std::sin(6.1 * t),
          0.5 * std::sin(1.3 * t + 1.0) + 0.3 * std::cos(3.7 * t)};
}

Synthetic MakeSynthetic(double t_d, double camera_noise_rad, const std::function<Eigen::Vector3d(double)>& rate) {
  Synthetic s;
  s.t_d = t_d;
  // murk's forward camera (C's z = B's x, C's x = −B's y), pitched down 0.15 rad, a little off.
  Eigen::Matrix3d R_B_C0;
  R_B_C0 << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  s.R_B_C = Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_B_C0 *
            ExpQ(Eigen::Vector3d(0.01, -0.02, 0.015)).toRotationMatrix();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const double duration = 30.0;
  // Truth at 20 kHz; the gyro at 200 Hz and the camera at 20 Hz sample it.
  constexpr double kFine = 20000.0;
  const Eigen::Quaterniond q_T_W = ExpQ(Eigen::Vector3d(0.3, 0.2, -0.1));
  Eigen::Quaterniond q_W_B = Eigen::Quaterniond::Identity();
  const int steps = static_cast<int>(duration * kFine);
  for (int i = 0; i <= steps; ++i) {
    const double t = i / kFine;
    if (i % 100 == 0)
      s.imu.push_back({static_cast<std::int64_t>(std::llround(t * 1e9)),
                       rate(t) + s.bias + 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng)), Eigen::Vector3d::Zero()});
    // A frame exposed at t is stamped t + t_d.
    if (i % 1000 == 0 && t + t_d > 0.5 && t + t_d < duration - 0.5) {
      const Eigen::Quaterniond q_T_C =
          q_T_W * q_W_B * Eigen::Quaterniond(s.R_B_C) * ExpQ(camera_noise_rad * Eigen::Vector3d(n(rng), n(rng), n(rng)));
      s.camera.push_back({static_cast<std::int64_t>(std::llround((t + t_d) * 1e9)), q_T_C});
    }
    q_W_B = (q_W_B * ExpQ(rate(t + 0.5 / kFine) / kFine)).normalized();
  }
  return s;
}

TEST(CalibrateCameraImu, RecoversRotationOffsetAndBias) {
  for (const double t_d : {0.015, -0.0073}) {
    const Synthetic s = MakeSynthetic(t_d, 0.0005, RigRate);
    const ImuCalibration c = CalibrateCameraImu(s.camera, s.imu, "synthetic");
    const double rotation_error_deg =
        Degrees(Eigen::AngleAxisd(s.R_B_C.transpose() * c.R_B_C).angle());
    EXPECT_LT(rotation_error_deg, 0.02) << "t_d " << t_d;
    EXPECT_NEAR(c.time_offset_s, t_d, 1e-4);
    EXPECT_NEAR(c.correlation_offset_s, t_d, 2e-3);  // the first guess
    EXPECT_GT(c.correlation, 0.95);
    EXPECT_LT((c.gyro_bias - s.bias).norm(), 5e-4);
    EXPECT_TRUE(c.converged);
    // The 1σ must be of the size of the errors (not absurdly small or large).
    EXPECT_GT(c.time_offset_sigma_s, 1e-6);
    EXPECT_LT(c.time_offset_sigma_s, 1e-4);
    EXPECT_LT(c.rotation_sigma_rad.maxCoeff() * 180 / M_PI, 0.02);
    EXPECT_EQ(c.rates.size(), s.camera.size() - 1);
  }
}

TEST(CalibrateCameraImu, DropsWrongPoses) {
  Synthetic s = MakeSynthetic(0.004, 0.0005, RigRate);
  // Five poses wrong by 10°: dropped as outliers, the result unharmed.
  for (std::size_t k = 50; k < s.camera.size(); k += 97) s.camera[k].q_T_C = s.camera[k].q_T_C * ExpQ({0.17, 0, 0});
  const ImuCalibration c = CalibrateCameraImu(s.camera, s.imu, "synthetic");
  EXPECT_GT(c.pairs_dropped, 0);
  EXPECT_LT(Degrees(Eigen::AngleAxisd(s.R_B_C.transpose() * c.R_B_C).angle()), 0.03);
  EXPECT_NEAR(c.time_offset_s, 0.004, 2e-4);
}

TEST(CalibrateCameraImu, RefusesRotationAboutOneAxis) {
  // Turning about the IMU's z axis alone leaves the rotation about it undetermined.
  const Synthetic s = MakeSynthetic(0.002, 0.0005, [](double t) { return Eigen::Vector3d(0, 0, std::sin(2 * t)); });
  try {
    CalibrateCameraImu(s.camera, s.imu, "synthetic");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic: too little rotation about one axis"), std::string::npos) << e.what();
  }
}

TEST(CalibrateCameraImu, RefusesAnotherRigsGyro) {
  // The gyro of one motion, the camera of another: the rates do not correlate.
  const Synthetic a = MakeSynthetic(0.0, 0.0005, RigRate);
  const Synthetic b = MakeSynthetic(0.0, 0.0005, [](double t) { return RigRate(t + 11.0); });
  try {
    CalibrateCameraImu(a.camera, b.imu, "synthetic");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic: the camera's and the gyro's rates do not match"), std::string::npos)
        << e.what();
  }
}

TEST(CalibrateCameraImu, RefusesFramesOutsideTheImuRecording) {
  Synthetic s = MakeSynthetic(0.0, 0.0005, RigRate);
  for (CameraOrientation& c : s.camera) c.s_ns += 60'000'000'000;  // a minute after the IMU stopped
  EXPECT_THROW(CalibrateCameraImu(s.camera, s.imu, "synthetic"), ConfigError);
}

}  // namespace
}  // namespace murk::calibration
