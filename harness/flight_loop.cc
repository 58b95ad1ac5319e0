#include "harness/flight_loop.h"

#include <algorithm>
#include <cmath>

#include "controller/figure8_trajectory.h"
#include "controller/waypoint_trajectory.h"
#include "models/cpu_clock.h"

namespace murk {
namespace {

std::int64_t Every(double physics_hz, double rate_hz) {
  return static_cast<std::int64_t>(std::llround(physics_hz / rate_hz));
}

// Independent, reproducible seeds for each random source of a run.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);  // splitmix64
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Touch-down: back at the rest height, nearly still.
constexpr double kLandedHeight_m = 0.03;
constexpr double kLandedSpeed_m_s = 0.1;
// The monitor's landing is over (the autopilot's landing detector) when the
// vehicle has been nearly still for this long with the thrust command below
// this share of its weight: it rests on whatever is under it.
constexpr double kTouchdownHold_s = 0.5;
constexpr double kTouchdownThrustShare = 0.85;
// A mission whose clock stands still this long after its end is over anyway.
constexpr double kMaxPause_s = 120.0;

}  // namespace

std::unique_ptr<controller::Trajectory> MakeReference(const controller::MissionParams& mission,
                                                      const Eigen::Vector3d& rest_W) {
  using controller::MissionParams;
  using controller::WaypointTrajectory;
  if (mission.type == controller::MissionType::kWaypoints) return std::make_unique<WaypointTrajectory>(rest_W, mission);
  // Take off to the figure-8's centre, fly it, land below the centre.
  const Eigen::Vector3d& c = mission.figure8.center_m;
  MissionParams up = mission;
  up.land = false;
  up.waypoints = {{c, mission.hold_s}};
  MissionParams down = mission;
  down.land = false;
  down.ground_idle_s = 0.0;
  down.waypoints = {{c, mission.hold_s}};
  if (mission.land) down.waypoints.push_back({Eigen::Vector3d(c.x(), c.y(), rest_W.z()), 0.0});
  auto sequence = std::make_unique<controller::TrajectorySequence>();
  sequence->Append(std::make_unique<WaypointTrajectory>(rest_W, up));
  sequence->Append(std::make_unique<controller::Figure8Trajectory>(mission.figure8, mission.yaw_rad));
  sequence->Append(std::make_unique<WaypointTrajectory>(c, down));
  return sequence;
}

void StepEvents::AwaitFrames() {
  for (sim::PendingFrame& f : forming) frames.push_back(f.frame.get());
  forming.clear();
}

FlightLoop::FlightLoop(const Scenario& scenario, int threads, EstimateFeed* feed)
    : scenario_(scenario),
      world_(scenario.params.world, scenario.vehicle),
      imu_(scenario.params.sensors.imu, DeriveSeed(scenario.params.seed, 0), scenario.params.sensors.imu_hardware,
           scenario.params.world.physics_rate_hz, DeriveSeed(scenario.params.seed, 3)),
      vibration_(scenario.params.sensors.imu_vibration, scenario.vehicle.mass_kg * kGravity_m_s2 / 4.0,
                 1.0 / scenario.params.world.physics_rate_hz, DeriveSeed(scenario.params.seed, 2)),
      attitude_(scenario.params.control.attitude, scenario.vehicle),
      pid_(scenario.params.control.pid, scenario.vehicle),
      mpc_(scenario.params.control.mpc, scenario.vehicle),
      use_mpc_(scenario.params.control.controller == ControllerKind::kMpc),
      feed_(scenario.params.control.state_source == StateSource::kEstimate ? feed : nullptr),
      latency_steps_(std::llround(scenario.params.estimator.latency_s * scenario.params.world.physics_rate_hz)),
      guidance_(scenario.params.control.safety, scenario.vehicle),
      obstacles_(world_),
      rest_W_(world_.State().p_W_B) {
  const auto& p = scenario.params;
  if (p.control.state_source == StateSource::kEstimate && !feed)
    throw std::logic_error("FlightLoop: control.state_source estimate needs the filter's feed");
  if (p.mission.type == controller::MissionType::kGoal) {
    PlannedMission planned = PlanGoalMission(scenario, world_, rest_W_);
    trajectory_ = std::move(planned.reference);
    plan_ = planned.summary;
  } else {
    trajectory_ = MakeReference(p.mission, rest_W_);
  }
  const double physics_hz = p.world.physics_rate_hz;
  imu_every_ = Every(physics_hz, p.sensors.imu.rate_hz);
  attitude_every_ = Every(physics_hz, p.control.attitude.rate_hz);
  control_every_ = Every(physics_hz, p.control.rate_hz);
  const double duration = p.duration_s > 0 ? p.duration_s : trajectory_->duration_s() + p.settle_s;
  end_ns_ = ToNanoseconds(duration);
  attitude_.Reset(world_.State());
  if (p.HasCameras())
    cameras_ = std::make_unique<sim::CameraSystem>(world_, scenario.rig(), p.obscurants,
                                                   scenario.materials, p.render,
                                                   DeriveSeed(p.seed, 1), threads > 1);
  ApplyEvents(0);
}

void FlightLoop::ApplyEvents(std::int64_t t_ns) {
  const auto& events = scenario_.params.events;
  // Events in the order of their times (the file's order breaks ties).
  while (true) {
    std::size_t next = events.size();
    for (std::size_t i = 0; i < events.size(); ++i)
      if (!(applied_ >> i & 1) && ToNanoseconds(events[i].time_s) <= t_ns &&
          (next == events.size() || events[i].time_s < events[next].time_s))
        next = i;
    if (next == events.size()) return;
    applied_ |= std::uint64_t{1} << next;
    const EventParams& e = events[next];
    if (!e.lights_off.empty()) world_.SetLights(e.lights_off, false);
    if (!e.lights_on.empty()) world_.SetLights(e.lights_on, true);
    if (e.ffc && cameras_) cameras_->ForceFfc(t_ns);
    if (!e.camera_off.empty()) cameras_off_.insert(CameraIdOf(e.camera_off));
    if (!e.camera_on.empty()) cameras_off_.erase(CameraIdOf(e.camera_on));
  }
}

bool FlightLoop::done() const {
  const std::int64_t t = world_.time_ns();
  if (emergency_landed_ && !armed_) return true;
  if (scenario_.params.duration_s > 0) return t >= end_ns_;  // a run of a given length
  return t >= end_ns_ + paused_ns_ || t >= end_ns_ + ToNanoseconds(kMaxPause_s);
}

// The frames whose stamp has come, out of those the lanes are forming (a
// camera in a dropout forms its frame, its state goes on, but delivers
// nothing).
void FlightLoop::DeliverFrames(std::int64_t t_ns, StepEvents& events) {
  for (sim::PendingFrame& f : cameras_->Step(world_)) {
    if (cameras_off_.count(f.camera) != 0) continue;
    auto later = std::upper_bound(in_flight_.begin(), in_flight_.end(), f.stamp_ns,
                                  [](std::int64_t t, const sim::PendingFrame& g) { return t < g.stamp_ns; });
    in_flight_.insert(later, std::move(f));
  }
  while (!in_flight_.empty() && in_flight_.front().stamp_ns <= t_ns) {
    events.forming.push_back(std::move(in_flight_.front()));
    in_flight_.pop_front();
  }
}

// Closed loop: the filter's snapshot of step k − d becomes the tick's state
// and the monitor's health; false while the filter is not up.
bool FlightLoop::SeeFilter(std::int64_t t_ns, ControlTick& tick, StepEvents& events) {
  const EstimateSnapshot seen = feed_->At(step_ - latency_steps_);
  tick.state = seen.odometry.State();
  const controller::SafetyMonitor::Decision d = guidance_.Update(
      {t_ns, seen.initialized, seen.tracked_landmarks, seen.position_sigma_m, seen.resets}, tick.state);
  events.reinitialize_filter = d.request_reinit;
  events.safety = guidance_.TakeEvents();
  return seen.initialized;
}

// Touch-down: the mission's landing back at the rest height, or (closed
// loop, and the monitor's landing) the vehicle resting on whatever is under
// it: the estimate's height may be off by centimetres, so "at the start
// height" is not known.  Disarms.
void FlightLoop::CheckTouchdown(std::int64_t t_ns, const VehicleState& truth, controller::SafetyMode mode,
                                bool mission_over) {
  using controller::SafetyMode;
  if (armed_ && mission_over && truth.p_W_B.z() - rest_W_.z() < kLandedHeight_m &&
      truth.v_W.norm() < kLandedSpeed_m_s) {
    armed_ = false;
    landed_ = true;
  }
  const bool settling_down =
      armed_ && (mode == SafetyMode::kLanding || (feed_ && mission_over && mode == SafetyMode::kNominal));
  if (!settling_down) return;
  const bool resting = truth.v_W.norm() < kLandedSpeed_m_s &&
                       command_.thrust_N < kTouchdownThrustShare * scenario_.vehicle.mass_kg * kGravity_m_s2;
  if (!resting) touchdown_ns_ = -1;
  else if (touchdown_ns_ < 0) touchdown_ns_ = t_ns;
  if (resting && ToSeconds(t_ns - touchdown_ns_) >= kTouchdownHold_s) {
    armed_ = false;
    (mode == SafetyMode::kLanding ? emergency_landed_ : landed_) = true;
  }
}

// The armed vehicle's command: motors off until the filter is up, the
// spin-up on the ground, then the guidance's law (the tracking law, or the
// descent after the mission's end in closed loop).
AttitudeThrustCommand FlightLoop::Command(std::int64_t t_ns, ControlTick& tick, double mission_s, bool mission_over,
                                          bool have_state, double dt) {
  const auto& p = scenario_.params;
  if (!have_state) return AttitudeThrustCommand{};
  if (feed_ && mission_s < p.mission.ground_idle_s) return guidance_.SpinUp(mission_s, p.mission.ground_idle_s);
  return guidance_.Command(t_ns, tick.state, [&] {
    if (feed_ && mission_over) {
      // Down from the landing's end until touchdown, on the estimate.
      return controller::LandCommand(tick.state, trajectory_->Sample(trajectory_->duration_s()).p_W.z(),
                                     mission_s - trajectory_->duration_s(), p.control.safety, scenario_.vehicle);
    }
    if (!use_mpc_) return pid_.Update(tick.reference, tick.state, dt);
    controller::MpcDiagnostics diagnostics;
    const AttitudeThrustCommand c = mpc_.Update(*trajectory_, mission_s, tick.state, dt, &diagnostics);
    tick.mpc_fallback = diagnostics.used_fallback;
    return c;
  });
}

// A control tick: the state the controller sees (the truth, or the
// filter's), the monitor, the mission's clock, touch-down, the command.
ControlTick FlightLoop::ControlStep(std::int64_t t_ns, const VehicleState& truth, StepEvents& events) {
  using controller::SafetyMode;
  const auto& p = scenario_.params;
  const double dt = 1.0 / p.control.rate_hz;
  ControlTick tick;
  tick.truth = truth;
  tick.state = truth;
  const bool have_state = feed_ ? SeeFilter(t_ns, tick, events) : true;
  tick.mode = guidance_.mode();
  // The mission's clock stands still while the monitor holds, and at the
  // end of the ground idle if the filter is not up yet (the idle covers its
  // static start, so only a filter that waits for a still IMU is late).
  const double clock_s = ToSeconds(t_ns - paused_ns_);
  if (armed_ && (tick.mode != SafetyMode::kNominal || (!have_state && clock_s >= p.mission.ground_idle_s)))
    paused_ns_ += ToNanoseconds(dt);
  const double mission_s = ToSeconds(t_ns - paused_ns_);
  tick.reference = trajectory_->Sample(mission_s);
  if (!obstacles_.empty()) tick.clearance_m = obstacles_.Distance(truth.p_W_B) - p.planning.grid.vehicle_radius_m;
  const bool mission_over = p.mission.land && mission_s >= trajectory_->duration_s();
  CheckTouchdown(t_ns, truth, tick.mode, mission_over);
  if (armed_) {
    const double cpu_start_ms = ThreadCpuMs();
    command_ = Command(t_ns, tick, mission_s, mission_over, have_state, dt);
    tick.controller_cpu_ms = ThreadCpuMs() - cpu_start_ms;
  } else {
    command_ = AttitudeThrustCommand{};
  }
  command_.t_ns = t_ns;
  tick.command = command_;
  tick.armed = armed_;
  return tick;
}

StepEvents FlightLoop::Step(bool await_frames) {
  StepEvents events;
  events.step = step_;
  const std::int64_t t_ns = world_.time_ns();
  ApplyEvents(t_ns);
  if (cameras_) DeliverFrames(t_ns, events);
  const VehicleState truth = world_.State();
  if (step_ % control_every_ == 0) events.control = ControlStep(t_ns, truth, events);
  if (step_ % attitude_every_ == 0) {
    rotor_command_N_ = armed_ ? attitude_.Update(command_, truth,
                                                 1.0 / scenario_.params.control.attitude.rate_hz)
                              : RotorThrusts{};
  }
  const bool imu_tick = step_ % imu_every_ == 0;
  GroundTruthRow row;
  if (imu_tick) {
    row.gyro_bias_rad_s = imu_.gyro_bias_rad_s();
    row.accel_bias_m_s2 = imu_.accel_bias_m_s2();
  }
  if (vibration_.enabled()) imu_.Vibrate(vibration_.Step(world_.rotor_thrusts()));
  row.truth = world_.Step(rotor_command_N_);
  const bool contact = !obstacles_.empty() && sim::CountObstacleContacts(world_) > 0;
  if (contact && !in_contact_) ++collisions_;
  in_contact_ = contact;
  if (imu_tick) {
    // The gyro's rate at t: MuJoCo's semi-implicit Euler turns the body over
    // [t, t + h] by ω(t + h)·h, so ω(t) is the rate of [t − h, t] (at t − h/2)
    // and the mean of ω(t) and ω(t + h) the rate at t.  ω(t) alone would put
    // the gyro h/2 = 0.5 ms behind the poses the cameras render, which murk
    // calibrate imu measures.  (The accelerometer's (v(t + h) − v(t))/h is at
    // t already.)
    const Eigen::Vector3d omega_B = 0.5 * (row.truth.state.omega_B + world_.State().omega_B);
    events.imu = imu_.Measure(t_ns, omega_B, row.truth.f_B);
    events.groundtruth = row;
  }
  ++step_;
  if (await_frames) events.AwaitFrames();
  return events;
}

}  // namespace murk
