#include "harness/identify.h"

#include <cmath>
#include <filesystem>

#include "controller/linear_mpc.h"
#include "sim/world.h"

namespace murk {

controller::StepResponse RecordAttitudeStep(const std::string& vehicle_file,
                                            const controller::AttitudeControlParams& attitude,
                                            const StepExperiment& experiment) {
  const VehicleSpec spec = LoadVehicleSpec(vehicle_file);
  sim::WorldParams wp;
  // The flat-ground world next to the vehicle's folder (models/worlds/).
  const std::filesystem::path models =
      std::filesystem::path(spec.mjcf.path).parent_path().parent_path();
  wp.environment.path = (models / "worlds" / "flat_ground.xml").string();
  wp.vehicle.path = vehicle_file;
  wp.start_position_m = Eigen::Vector3d(0.0, 0.0, 100.0);  // far from the ground
  wp.physics_rate_hz = experiment.physics_rate_hz;
  sim::World world(wp, spec);
  controller::AttitudeController autopilot(attitude, spec);
  autopilot.Reset(world.State());

  AttitudeThrustCommand cmd;
  cmd.thrust_N = spec.mass_kg * kGravity_m_s2;
  const double dt = 1.0 / experiment.physics_rate_hz;
  const int every = std::max(1, static_cast<int>(std::lround(experiment.physics_rate_hz / attitude.rate_hz)));
  const int axis = experiment.axis == "pitch" ? 1 : 0;
  RotorThrusts rotors{};
  controller::StepResponse response;
  response.amplitude = experiment.amplitude_rad;
  const int settle = static_cast<int>(std::lround(experiment.settle_s / dt));
  const int record = static_cast<int>(std::lround(experiment.record_s / dt));
  for (int k = 0; k < settle + record; ++k) {
    if (k == settle) (axis == 0 ? cmd.roll_rad : cmd.pitch_rad) = experiment.amplitude_rad;
    if (k % every == 0) rotors = autopilot.Update(cmd, world.State(), every * dt);
    world.Step(rotors);
    if (k >= settle) {
      response.t_s.push_back((k - settle + 1) * dt);
      response.y.push_back(controller::RollPitchOf(world.State().q_W_B)[axis]);
    }
  }
  return response;
}

}  // namespace murk
