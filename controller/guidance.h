// The safety monitor's mode as a control law, for every host that flies on
// the filter (the simulated flight, harness/flight_loop.cc; murk_ros,
// apps/ros/ros_node.cc):
//   nominal         the host's tracking law (the MPC or the PID on its
//                   reference), passed in as `track`;
//   reinitializing  HoldCommand at z_hold, the estimate's height on the
//                   tick the monitor left nominal;
//   landing         LandCommand down from z_hold, timed from the tick the
//                   landing began;
// and, before take-off, the ground spin-up: level, thrust
//   T(t) = s · m·g · clamp(t / t_idle, 0, 1),  s = kSpinUpThrustShare,
// so that the filter's static start sees no thrust step and a controller
// on a millimetre-wandering estimate does not rock the vehicle on its skids.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "controller/safety_monitor.h"
#include "models/messages.h"
#include "models/vehicle_spec.h"

namespace murk::controller {

class Guidance {
 public:
  /// The share of the weight the spin-up reaches at the end of the idle.
  static constexpr double kSpinUpThrustShare = 0.8;

  Guidance(const SafetyParams& params, const VehicleSpec& vehicle);

  /// The monitor's decision on `health`; `estimate` is the state the filter
  /// gave with it (its height is held when the mode leaves nominal).
  SafetyMonitor::Decision Update(const FilterHealth& health, const VehicleState& estimate);

  /// The command of the current mode at t_ns on `estimate`: in nominal,
  /// `track()`'s.
  AttitudeThrustCommand Command(std::int64_t t_ns, const VehicleState& estimate,
                                const std::function<AttitudeThrustCommand()>& track) const;

  /// The ground spin-up at `t_s` of a ground idle of `idle_s`.
  AttitudeThrustCommand SpinUp(double t_s, double idle_s) const;

  SafetyMode mode() const { return monitor_.mode(); }
  /// The height held (and landed from) since the mode left nominal.
  double hold_z_m() const { return hold_z_m_; }
  std::vector<SafetyEvent> TakeEvents() { return monitor_.TakeEvents(); }

 private:
  SafetyParams params_;
  VehicleSpec vehicle_;
  SafetyMonitor monitor_;
  double hold_z_m_{0.0};
  std::int64_t landing_start_ns_{0};
};

}  // namespace murk::controller
