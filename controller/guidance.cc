#include "controller/guidance.h"

#include <algorithm>

namespace murk::controller {

Guidance::Guidance(const SafetyParams& params, const VehicleSpec& vehicle)
    : params_(params), vehicle_(vehicle), monitor_(params) {}

SafetyMonitor::Decision Guidance::Update(const FilterHealth& health, const VehicleState& estimate) {
  const SafetyMode before = monitor_.mode();
  const SafetyMonitor::Decision d = monitor_.Update(health);
  if (before == SafetyMode::kNominal && d.mode != SafetyMode::kNominal) hold_z_m_ = estimate.p_W_B.z();
  if (before != SafetyMode::kLanding && d.mode == SafetyMode::kLanding) landing_start_ns_ = health.t_ns;
  return d;
}

AttitudeThrustCommand Guidance::Command(std::int64_t t_ns, const VehicleState& estimate,
                                        const std::function<AttitudeThrustCommand()>& track) const {
  switch (monitor_.mode()) {
    case SafetyMode::kReinitializing:
      return HoldCommand(estimate, hold_z_m_, params_, vehicle_);
    case SafetyMode::kLanding:
      return LandCommand(estimate, hold_z_m_, ToSeconds(t_ns - landing_start_ns_), params_, vehicle_);
    case SafetyMode::kNominal:
      break;
  }
  return track();
}

AttitudeThrustCommand Guidance::SpinUp(double t_s, double idle_s) const {
  AttitudeThrustCommand c;
  c.thrust_N = kSpinUpThrustShare * vehicle_.mass_kg * kGravity_m_s2 * std::clamp(t_s / idle_s, 0.0, 1.0);
  return c;
}

}  // namespace murk::controller
