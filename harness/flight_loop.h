// The lock-step simulation loop of one scenario, deterministic.  Each
// physics step advances the world; the IMU, the attitude loop and the
// position controller run on the physics clock at their own rates, and the
// mission arms the vehicle at the start and disarms it after touch-down.
//
// The position controller flies on control.state_source: the ground truth,
// or the filter's estimate (closed loop).  In closed loop the estimate comes
// through an EstimateFeed (harness/estimate_feed.h), estimator.latency_s
// old, and the safety monitor (controller/safety_monitor.h) watches the
// filter's health: while it re-initialises the filter the vehicle holds
// attitude and altitude on the estimate, and if that fails it lands.  On
// the ground the motors are off until the filter has initialised, then spin
// up level until the idle ends; the mission's clock stands still while the
// monitor holds (and if the filter is not up when the idle ends), so the
// mission resumes where it stopped.  Its landing descends until the vehicle
// rests.  The attitude loop is the autopilot's and reads the true attitude
// and rate (its own AHRS).
//
// A camera frame is delivered at its stamp (exposure + the camera's true
// time offset), not at its exposure.
// With more than one thread the cameras form their frames on threads of
// their own (sim/camera_system.h) while the physics goes on; the flight and
// its frames are the same whatever the thread count.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "controller/attitude_controller.h"
#include "controller/guidance.h"
#include "controller/linear_mpc.h"
#include "controller/position_pid.h"
#include "controller/safety_monitor.h"
#include "controller/trajectory.h"
#include "drivers/sensor_source.h"
#include "models/messages.h"
#include "harness/estimate_feed.h"
#include "harness/mission_planning.h"
#include "harness/scenario.h"
#include "sim/camera_system.h"
#include "sim/imu_model.h"
#include "sim/occupancy_builder.h"
#include "sim/world.h"

namespace murk {

/// Ground truth at an IMU tick: state, specific force and the IMU's biases
/// (a row of groundtruth.csv).
struct GroundTruthRow {
  sim::TruthSample truth;
  Eigen::Vector3d gyro_bias_rad_s{Eigen::Vector3d::Zero()};
  Eigen::Vector3d accel_bias_m_s2{Eigen::Vector3d::Zero()};

  /// As a recording's truth holds it (drivers/sensor_source.h).
  drivers::GroundTruthSample Sample() const { return {truth.state, gyro_bias_rad_s, accel_bias_m_s2}; }
};

/// A control tick: the reference, the state the controller saw, the truth
/// and the command.
struct ControlTick {
  controller::TrajectoryPoint reference;
  VehicleState state;  // what the controller flew on: the truth or the estimate
  VehicleState truth;
  controller::SafetyMode mode{controller::SafetyMode::kNominal};
  AttitudeThrustCommand command;
  bool armed{true};
  double controller_cpu_ms{0.0};  // CPU time of the position controller's update
  bool mpc_fallback{false};       // the MPC's QP failed and its LQR law flew
  // Distance from the vehicle (a sphere of planning.grid.vehicle_radius_m
  // about B) to the nearest obstacle, m; empty in a world without obstacles.
  std::optional<double> clearance_m;
};

/// What happened during one physics step.
struct StepEvents {
  std::int64_t step{0};  // its index, 0, 1, …
  std::optional<ImuSample> imu;
  std::optional<GroundTruthRow> groundtruth;  // with every IMU sample
  std::optional<ControlTick> control;
  std::vector<sim::CameraFrame> frames;       // camera frames due at this step, once awaited
  std::vector<sim::PendingFrame> forming;     // those still forming (Step(false))
  bool reinitialize_filter{false};            // the safety monitor asks for it, at this step
  std::vector<controller::SafetyEvent> safety;  // the monitor's transitions at this step

  /// Waits for the frames still forming and moves them to `frames`, in order.
  void AwaitFrames();
};

class FlightLoop {
 public:
  /// Builds the world and the mission's reference (a goal mission is planned
  /// here: no path → ConfigError naming start, goal and reason).  `threads`:
  /// 1 runs everything on the caller's thread, more forms each camera's
  /// frames on a thread of its own.  `feed`: the filter's output, required
  /// when control.state_source is estimate (a std::logic_error otherwise).
  explicit FlightLoop(const Scenario& scenario, int threads = 1, EstimateFeed* feed = nullptr);

  /// One physics step.  `await_frames` false leaves the step's frames
  /// forming (StepEvents::forming), for a consumer that awaits them later.
  StepEvents Step(bool await_frames = true);

  std::int64_t time_ns() const { return world_.time_ns(); }
  /// The run's end: duration_s, or the mission's end later by the time its
  /// clock stood still.
  std::int64_t end_ns() const { return scenario_.params.duration_s > 0 ? end_ns_ : end_ns_ + paused_ns_; }
  /// The run's end was reached, or the monitor's landing is over.
  bool done() const;
  bool armed() const { return armed_; }
  /// True once the vehicle touched down and was disarmed at the mission's end.
  bool landed() const { return landed_; }
  /// True once the safety monitor's landing touched down.
  bool emergency_landed() const { return emergency_landed_; }
  const sim::World& world() const { return world_; }
  const controller::Trajectory& trajectory() const { return *trajectory_; }
  /// The planning of a goal mission (empty for other missions).
  const std::optional<PlanSummary>& plan() const { return plan_; }
  /// Contacts begun between the vehicle and an obstacle so far.
  int collisions() const { return collisions_; }
  /// The cameras, or null when the scenario has none.
  sim::CameraSystem* cameras() { return cameras_.get(); }

 private:
  void ApplyEvents(std::int64_t t_ns);
  void DeliverFrames(std::int64_t t_ns, StepEvents& events);
  ControlTick ControlStep(std::int64_t t_ns, const VehicleState& truth, StepEvents& events);
  bool SeeFilter(std::int64_t t_ns, ControlTick& tick, StepEvents& events);
  void CheckTouchdown(std::int64_t t_ns, const VehicleState& truth, controller::SafetyMode mode, bool mission_over);
  AttitudeThrustCommand Command(std::int64_t t_ns, ControlTick& tick, double mission_s, bool mission_over,
                                bool have_state, double dt);

  const Scenario& scenario_;
  sim::World world_;
  sim::ImuModel imu_;
  sim::RotorVibration vibration_;
  controller::AttitudeController attitude_;
  controller::PositionPid pid_;
  controller::LinearMpc mpc_;
  bool use_mpc_;
  EstimateFeed* feed_;
  std::int64_t latency_steps_{0};
  controller::Guidance guidance_;        // the safety monitor and its hold and landing
  std::int64_t touchdown_ns_{-1};        // … and the vehicle has rested since
  std::int64_t paused_ns_{0};            // the mission's clock stood still this long
  std::deque<sim::PendingFrame> in_flight_;  // frames formed or forming, before their stamp
  sim::ObstacleField obstacles_;
  std::optional<PlanSummary> plan_;
  std::unique_ptr<controller::Trajectory> trajectory_;
  int collisions_{0};
  bool in_contact_{false};
  std::unique_ptr<sim::CameraSystem> cameras_;
  std::uint64_t applied_{0};  // bit i: events[i] has happened
  std::set<CameraId> cameras_off_;  // cameras in a dropout
  Eigen::Vector3d rest_W_;
  std::int64_t imu_every_, attitude_every_, control_every_;
  std::int64_t step_{0};
  std::int64_t end_ns_;
  AttitudeThrustCommand command_{};
  RotorThrusts rotor_command_N_{};
  bool armed_{true};
  bool landed_{false};
  bool emergency_landed_{false};
};

/// The reference trajectory of a waypoint or figure-8 mission that starts
/// with B resting at `rest_W`: take-off, the flight, landing.
std::unique_ptr<controller::Trajectory> MakeReference(const controller::MissionParams& mission,
                                                      const Eigen::Vector3d& rest_W);

}  // namespace murk
