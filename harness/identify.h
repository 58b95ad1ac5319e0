// `murk identify`: step-response identification of the simulated vehicle's
// closed-loop attitude response (the autopilot's attitude/rate loop, mixer,
// motor lag and rigid body), as the first-order model of
// controller/attitude_identification.h that the linear MPC uses.
//
// The vehicle hovers high above the flat-ground world at hover thrust; after
// `settle_s` the roll (or pitch) command steps to `amplitude_rad` and the
// ZYX roll (or pitch) angle is recorded at every physics step for
// `record_s`.
#pragma once

#include <string>

#include "controller/attitude_controller.h"
#include "controller/attitude_identification.h"
#include "models/vehicle_spec.h"

namespace murk {

struct StepExperiment {
  std::string axis{"roll"};  // roll | pitch
  double amplitude_rad{0.1};
  double settle_s{1.0};
  double record_s{2.0};
  double physics_rate_hz{1000.0};
};

/// Runs one step experiment on the vehicle of `vehicle_file` with the
/// autopilot gains `attitude`.  Throws ConfigError for a bad vehicle file.
controller::StepResponse RecordAttitudeStep(const std::string& vehicle_file,
                                            const controller::AttitudeControlParams& attitude,
                                            const StepExperiment& experiment);

}  // namespace murk
