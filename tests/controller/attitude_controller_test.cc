#include "controller/attitude_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "models/geometry.h"
#include "sim/world.h"

namespace murk::controller {
namespace {

const std::string kRoot = MURK_SOURCE_DIR;

TEST(AttitudeAngles, YawAndTiltOfKnownRotations) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(YawOf(q), 0.7, 1e-12);
  EXPECT_NEAR(TiltOf(q), 0.2, 1e-12);
}

// Closed loop on the simulated vehicle: a roll step of 0.1 rad at hover
// thrust reaches 63 % in about the documented 0.3 s and settles without a
// large overshoot.
TEST(AttitudeController, RollStepResponseOnTheSimulatedVehicle) {
  const VehicleSpec spec = LoadVehicleSpec(kRoot + "/models/vehicles/m100.yaml");
  sim::WorldParams wp;
  wp.environment.path = kRoot + "/models/worlds/flat_ground.xml";
  wp.vehicle.path = kRoot + "/models/vehicles/m100.yaml";
  wp.start_position_m = Eigen::Vector3d(0, 0, 100.0);
  sim::World world(wp, spec);
  AttitudeControlParams params;
  AttitudeController ctrl(params, spec);
  ctrl.Reset(world.State());
  AttitudeThrustCommand cmd;
  cmd.thrust_N = spec.mass_kg * kGravity_m_s2;
  const int every = static_cast<int>(1000.0 / params.rate_hz);
  RotorThrusts rotors{};
  auto fly = [&](double seconds, auto&& on_step) {
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
      if (k % every == 0) rotors = ctrl.Update(cmd, world.State(), 1.0 / params.rate_hz);
      world.Step(rotors);
      on_step(world.State());
    }
  };
  fly(1.0, [](const VehicleState&) {});  // spin up, level
  cmd.roll_rad = 0.1;
  const std::int64_t t0 = world.time_ns();
  double t63 = -1.0, peak = 0.0;
  fly(2.0, [&](const VehicleState& s) {
    const Eigen::Vector3d z = s.q_W_B * Eigen::Vector3d::UnitZ();
    const double roll = std::atan2(-z.y(), z.z());
    peak = std::max(peak, roll);
    if (t63 < 0 && roll >= 0.0632) t63 = ToSeconds(s.t_ns - t0);
  });
  EXPECT_GT(t63, 0.2);
  EXPECT_LT(t63, 0.45);
  EXPECT_LT(peak, 0.11);
  std::printf("roll step: 63 %% after %.3f s, peak %.4f rad\n", t63, peak);
}

}  // namespace
}  // namespace murk::controller
