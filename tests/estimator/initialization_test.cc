// The static start's helpers of estimator/initialization.h.
#include "estimator/initialization.h"

#include <gtest/gtest.h>

#include <cmath>

namespace murk::estimator {
namespace {

// The rest's noise: a sensor whose samples scatter by σ per axis at rate f
// has density σ/√f; a calibration value far above it is lowered to
// max_ratio times it, one below is kept.
TEST(CheckImuNoise, LowersOnlyDensitiesTheRestContradictsFromAbove) {
  std::vector<ImuSample> rest;
  for (int i = 0; i < 400; ++i) {
    const double s = (i % 2 ? 1.0 : -1.0);  // ±σ alternately: the sample std is σ·√(400/399)
    rest.push_back({static_cast<std::int64_t>(i) * 5'000'000, Eigen::Vector3d::Constant(1e-3 * s),
                    Eigen::Vector3d(0.0, 0.0, 9.81) + Eigen::Vector3d::Constant(0.01 * s)});
  }
  const RestNoise r = MeasureRestNoise(rest);
  const double dt_root = std::sqrt(0.005), unbias = std::sqrt(400.0 / 399.0);
  EXPECT_NEAR(r.gyro_rad_s_rthz, 1e-3 * unbias * dt_root, 1e-12);
  EXPECT_NEAR(r.accel_m_s2_rthz, 0.01 * unbias * dt_root, 1e-12);
  ImuNoiseParams given;
  given.accel_noise_density_m_s2_rthz = 0.18;    // 255× the rest's
  given.gyro_noise_density_rad_s_rthz = 1e-5;    // below the rest's: kept
  std::vector<std::string> lines;
  const ImuNoiseParams used = CheckImuNoise(given, r, 30.0, &lines);
  std::string why;
  for (const std::string& line : lines) why += line + "\n";
  EXPECT_NEAR(used.accel_noise_density_m_s2_rthz, 30.0 * r.accel_m_s2_rthz, 1e-12);
  EXPECT_EQ(used.gyro_noise_density_rad_s_rthz, 1e-5);
  EXPECT_EQ(used.accel_random_walk_m_s3_rthz, given.accel_random_walk_m_s3_rthz);
  EXPECT_NE(why.find("accelerometer noise density 0.18"), std::string::npos) << why;
  EXPECT_EQ(why.find("gyroscope"), std::string::npos) << why;
  // Off, or nothing measured: the given values.
  EXPECT_EQ(CheckImuNoise(given, r, 0.0).accel_noise_density_m_s2_rthz, 0.18);
  EXPECT_EQ(CheckImuNoise(given, RestNoise{}, 30.0).accel_noise_density_m_s2_rthz, 0.18);
  EXPECT_EQ(MeasureRestNoise(std::vector<ImuSample>(rest.begin(), rest.begin() + 5)).accel_m_s2_rthz, 0.0);
}

}  // namespace
}  // namespace murk::estimator
