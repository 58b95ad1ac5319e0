// The simulated sensors as a real vehicle's: an IMU that reads 1 g from the
// first sample of a vehicle standing on the ground.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "harness/flight_loop.h"
#include "harness/scenario.h"

namespace murk {
namespace {

TEST(SensorRealism, FirstImuSampleOfARecordingReadsOneG) {
  const Scenario scenario = LoadScenario(std::string(MURK_SOURCE_DIR) + "/scenarios/hover.yaml", {});
  FlightLoop loop(scenario, 1, nullptr);
  const ImuNoiseParams& n = scenario.params.sensors.imu;
  // 1 g ± the sensor's noise: white noise per sample and the turn-on bias.
  const double sigma = std::hypot(n.accel_noise_density_m_s2_rthz * std::sqrt(n.rate_hz), n.accel_turn_on_bias_m_s2);
  for (int k = 0; k < 20; ++k) {
    const StepEvents e = loop.Step(true);
    if (!e.imu) continue;
    EXPECT_NEAR(e.imu->f_B.norm(), kGravity_m_s2, 5.0 * sigma) << "sample at step " << k;
    EXPECT_LT(e.imu->omega_B.norm(), 5.0 * (n.gyro_noise_density_rad_s_rthz * std::sqrt(n.rate_hz) + n.gyro_turn_on_bias_rad_s));
  }
}

}  // namespace
}  // namespace murk
