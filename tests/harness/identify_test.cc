#include "harness/identify.h"

#include <gtest/gtest.h>

#include <cmath>

namespace murk {
namespace {

const std::string kVehicle = std::string(MURK_SOURCE_DIR) + "/models/vehicles/m100.yaml";

// Time at which the response first reaches `fraction` of its final value.
double RiseTime(const controller::StepResponse& r, double fraction) {
  const double target = fraction * r.y.back();
  for (std::size_t i = 0; i < r.y.size(); ++i)
    if (std::abs(r.y[i]) >= std::abs(target)) return r.t_s[i];
  return -1.0;
}

controller::StepResponse ModelResponse(const controller::FirstOrderModel& m,
                                       const controller::StepResponse& like) {
  controller::StepResponse out = like;
  for (std::size_t i = 0; i < out.t_s.size(); ++i)
    out.y[i] = controller::FirstOrderStep(m, like.amplitude, like.t_s[i]);
  return out;
}

double RmsError(const controller::StepResponse& a, const controller::StepResponse& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.y.size(); ++i) sum += (a.y[i] - b.y[i]) * (a.y[i] - b.y[i]);
  return std::sqrt(sum / static_cast<double>(a.y.size()));
}

// The constants stored in m100.yaml (identified with 0.1 rad steps)
// reproduce a different step on the simulated vehicle, on both axes,
// within 10 %: its rise time to 63 % (the time constant), its final value,
// and the RMS difference over the response (relative to the step).  The
// shape differs more pointwise (~20 % just after the step, and the 90 % rise
// comes ~0.2 s earlier than the model's): the true response is of second
// order (attitude P, rate P, motor lag), starts with zero slope and then
// rises faster than an exponential.
TEST(Identify, StoredConstantsReproduceAStepWithinTenPercent) {
  const VehicleSpec spec = LoadVehicleSpec(kVehicle);
  for (const char* axis : {"roll", "pitch"}) {
    StepExperiment e;
    e.axis = axis;
    e.amplitude_rad = -0.15;
    e.record_s = 2.5;
    const controller::StepResponse sim = RecordAttitudeStep(kVehicle, {}, e);
    controller::FirstOrderModel stored;
    stored.time_constant_s = e.axis == "roll" ? spec.roll_time_constant_s : spec.pitch_time_constant_s;
    stored.gain = e.axis == "roll" ? spec.roll_gain : spec.pitch_gain;
    const controller::StepResponse model = ModelResponse(stored, sim);
    for (double fraction : {0.63}) {
      const double t_sim = RiseTime(sim, fraction), t_model = RiseTime(model, fraction);
      EXPECT_NEAR(t_model, t_sim, 0.1 * t_sim) << axis << " rise to " << fraction;
    }
    EXPECT_NEAR(model.y.back(), sim.y.back(), 0.1 * std::abs(e.amplitude_rad)) << axis;
    EXPECT_LT(RmsError(sim, model), 0.1 * std::abs(e.amplitude_rad)) << axis;
  }
}

// On a response that is exactly first order the fit recovers τ and k.
TEST(Identify, FitRecoversAFirstOrderResponse) {
  controller::StepResponse r;
  r.amplitude = 0.2;
  const controller::FirstOrderModel truth{1.3, 0.42, 0.0};
  for (int i = 1; i <= 3000; ++i) {
    r.t_s.push_back(i * 1e-3);
    r.y.push_back(controller::FirstOrderStep(truth, r.amplitude, i * 1e-3));
  }
  const controller::FirstOrderModel fit = controller::FitFirstOrderStep(r);
  EXPECT_NEAR(fit.time_constant_s, 0.42, 1e-5);
  EXPECT_NEAR(fit.gain, 1.3, 1e-5);
  EXPECT_LT(fit.rms_error, 1e-6);
  EXPECT_LT(controller::RelativeStepError(fit, r), 1e-4);
}

}  // namespace
}  // namespace murk
