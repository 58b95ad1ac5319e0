// murk_ros: the filter, the safety monitor and the MPC on live ROS1 topics
// (docs/hardware.md, "The ROS1 node").
//   murk_ros --config node.yaml        (or the private parameter ~config)
// Subscribes to the rig file's IMU and camera topics, pushes them into the
// filter session (estimator/filter_session.h) as `murk replay` does, with a
// reorder window (messages in stamp order, IMU first on ties; the world
// frame is the start: position 0, yaw 0 where the filter initialises), and
// publishes
//   topics.odometry  nav_msgs/Odometry at every IMU sample once initialised:
//                    pose of body in world with its 6×6 covariance (δp, δθ in
//                    world axes), twist in body axes (v_B = R_W_Bᵀ·v_W, ω_B)
//                    with the velocity's covariance (angular part unknown: 0)
//   /tf              world → body, with every odometry message
//   topics.health    diagnostic_msgs/DiagnosticArray at 10 Hz: the filter
//                    (initialized, diverged, resets, tracked landmarks, σ_p)
//                    and the safety monitor (its mode)
//   topics.command   sensor_msgs/Joy at control.rate_hz: the MPC's (or the
//                    monitor's hold / landing) command in the DJI Onboard SDK
//                    ROS convention of /dji_sdk/flight_control_setpoint_generic:
//                    axes = [roll (rad), pitch (rad), thrust (% of the rotors'
//                    total maximum), yaw rate (rad/s, about up), flag 0x2A =
//                    VERTICAL_THRUST | HORIZONTAL_ANGLE | YAW_RATE |
//                    HORIZONTAL_BODY]; angles in murk's FLU body frame
//                    (dji_sdk converts to FRD).
// The goal it hovers at: the first estimate (where the filter initialised),
// or the latest geometry_msgs/PoseStamped on topics.goal (world frame).  The
// node neither arms nor takes off: the pilot does, then hands over control.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Joy.h>
#include <tf2_msgs/TFMessage.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "controller/attitude_controller.h"
#include "controller/linear_mpc.h"
#include "controller/guidance.h"
#include "controller/trajectory.h"
#include "drivers/rig_file.h"
#include "drivers/ros_messages.h"
#include "estimator/estimator_params.h"
#include "estimator/filter_session.h"
#include "estimator/reorder_buffer.h"
#include "models/config.h"
#include "models/geometry.h"
#include "models/vehicle_spec.h"

namespace murk::ros1 {
namespace {

using drivers::BytesPerPixelOf;
using drivers::CheckImageMsg;
using drivers::FromMsg;
using drivers::RigFile;
using drivers::RosTime;
using drivers::StampNs;

struct NodeTopics {
  std::string odometry{"/murk/odometry"};
  std::string health{"/murk/health"};
  std::string command{"/dji_sdk/flight_control_setpoint_generic"};
  std::string goal{"/murk/goal"};

  template <class V>
  void Visit(V& v) {
    v("odometry", odometry);
    v("health", health);
    v("command", command);
    v("goal", goal);
  }
};

struct NodeFrames {
  std::string world{"world"};
  std::string body{"body"};

  template <class V>
  void Visit(V& v) {
    v("world", world);
    v("body", body);
  }
};

struct NodeControl {
  double rate_hz{100.0};  // the MPC's rate, on IMU stamps
  FilePath vehicle;       // a vehicle spec (models/vehicles/m100.yaml); unset: the built-in M100
  controller::LinearMpcParams mpc;
  controller::SafetyParams safety;

  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, InRange(1.0, 1000.0));
    v("vehicle", vehicle);
    v("mpc", mpc);
    v("safety", safety);
  }
};

/// The node's parameter file.
struct NodeParams {
  FilePath rig;                     // topics and calibration (drivers/rig_file.h)
  double reorder_window_s{0.02};    // messages are held this long to restore stamp order
  double camera_wait_s{2.0};        // a rig camera silent this long after the first IMU sample is left out
  estimator::EstimatorParams estimator;
  NodeControl control;
  NodeTopics topics;
  NodeFrames frames;

  template <class V>
  void Visit(V& v) {
    v("rig", rig);
    v("reorder_window_s", reorder_window_s, InRange(0.0, 1.0));
    v("camera_wait_s", camera_wait_s, InRange(0.0, 60.0));
    v("estimator", estimator);
    v("control", control);
    v("topics", topics);
    v("frames", frames);
  }
};

// The DJI Onboard SDK's control flag: VERTICAL_THRUST 0x20 | HORIZONTAL_ANGLE
// 0x00 | YAW_RATE 0x08 | HORIZONTAL_BODY 0x02 (| STABLE_DISABLE 0x00).
constexpr int kDjiThrustAngleYawRateFlag = 0x2A;

// A constant reference: hover at a point with a heading.
class HoverAt : public controller::Trajectory {
 public:
  HoverAt(const Eigen::Vector3d& p_W, double yaw_rad) {
    point_.p_W = p_W;
    point_.yaw_rad = yaw_rad;
  }
  controller::TrajectoryPoint Sample(double) const override { return point_; }
  double duration_s() const override { return 0.0; }

 private:
  controller::TrajectoryPoint point_;
};

class Node : private estimator::SessionSink {
 public:
  Node(ros::NodeHandle& nh, const NodeParams& params, const RigFile& rig)
      : params_(params),
        rig_(rig),
        vehicle_(params.control.vehicle.path.empty() ? VehicleSpec{} : LoadVehicleSpec(params.control.vehicle.path)),
        mpc_(params.control.mpc, vehicle_),
        guidance_(params.control.safety, vehicle_),
        before_start_(ToNanoseconds(params.reorder_window_s)) {
    roles_.resize(rig_.cameras.size());
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>(params_.topics.odometry, 100);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 100);
    health_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>(params_.topics.health, 10);
    command_pub_ = nh.advertise<sensor_msgs::Joy>(params_.topics.command, 10);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    subscribers_.push_back(nh.subscribe(rig_.imu_topic.name, 1000, &Node::OnImu, this, hints));
    for (std::size_t i = 0; i < rig_.cameras.size(); ++i)
      subscribers_.push_back(nh.subscribe<sensor_msgs::Image>(
          rig_.cameras[i].topic.name, 20, [this, i](const sensor_msgs::ImageConstPtr& m) { OnImage(i, *m); }, nullptr,
          hints));
    subscribers_.push_back(nh.subscribe(params_.topics.goal, 1, &Node::OnGoal, this));
  }

  /// One line for the log at the end.
  std::string Summary() const {
    char b[256];
    const bool up = session_ && session_->filter().initialized();
    const Odometry o = up ? session_->filter().Estimate() : Odometry{};
    std::snprintf(b, sizeof b,
                  "murk_ros: %d IMU samples, %d/%d images (visible/thermal), %d dropped late, initialized %d, "
                  "final p_W_B %.3f %.3f %.3f",
                  imu_count_, frames_[0], frames_[1], session_ ? session_->dropped_late() : 0, up ? 1 : 0,
                  o.p_W_B.x(), o.p_W_B.y(), o.p_W_B.z());
    return b;
  }

 private:
  void OnImu(const sensor_msgs::ImuConstPtr& m) {
    if (!first_imu_ns_) first_imu_ns_ = StampNs(m->header);
    Accept(FromMsg(*m));
  }

  void OnImage(std::size_t i, const sensor_msgs::Image& m) {
    const RigFile::Camera& rc = rig_.cameras[i];
    const std::string wrong = CheckImageMsg(m, rc.calibration.intrinsics, rc.sensor_path);
    if (!wrong.empty()) {
      ROS_ERROR_THROTTLE(5.0, "%s: '%s': %s (dropped)", rc.topic.where.c_str(), rc.topic.name.c_str(), wrong.c_str());
      return;
    }
    const CameraId id = BytesPerPixelOf(m.encoding) == 2 ? CameraId::kThermal : CameraId::kVisible;
    if (!roles_[i]) {
      for (std::size_t j = 0; j < roles_.size(); ++j)
        if (roles_[j] == id) {
          ROS_ERROR_THROTTLE(5.0, "%s: '%s' is a second %s camera; murk has one of each (dropped)",
                             rc.topic.where.c_str(), rc.topic.name.c_str(), NameOf(id));
          return;
        }
      roles_[i] = id;
    }
    if (*roles_[i] != id) {
      ROS_ERROR_THROTTLE(5.0, "%s: '%s': encoding '%s' changed (dropped)", rc.topic.where.c_str(), rc.topic.name.c_str(),
                         m.encoding.c_str());
      return;
    }
    if (session_ && excluded_[i]) return;  // left out when the filter started
    const int depth = rc.bit_depth > 0 ? rc.bit_depth : (id == CameraId::kThermal ? 16 : 8);
    Accept(FromMsg(m, id, depth));
  }

  void OnGoal(const geometry_msgs::PoseStampedConstPtr& m) {
    const auto& p = m->pose;
    const Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    goal_ = std::make_unique<HoverAt>(Eigen::Vector3d(p.position.x, p.position.y, p.position.z),
                                      YawOf(q.normalized()));
    ROS_INFO("murk_ros: new goal %.2f %.2f %.2f", p.position.x, p.position.y, p.position.z);
  }

  // The filter starts once every rig camera's role is known (its first
  // image's encoding), or camera_wait_s after the first IMU sample without
  // the silent ones; messages before are dropped (the world frame is the
  // start anyway).
  bool StartFilter(std::int64_t now_ns) {
    if (session_) return true;
    bool all = true;
    for (const auto& r : roles_) all = all && r.has_value();
    if (!all && (!first_imu_ns_ || now_ns - *first_imu_ns_ < ToNanoseconds(params_.camera_wait_s))) return false;
    RigCalibration calib;
    calib.visible.enabled = calib.thermal.enabled = false;
    excluded_.assign(roles_.size(), false);
    for (std::size_t i = 0; i < roles_.size(); ++i) {
      if (!roles_[i]) {
        excluded_[i] = true;
        ROS_WARN("murk_ros: no image on %s within %.1f s: the filter runs without it",
                 rig_.cameras[i].topic.name.c_str(), params_.camera_wait_s);
        continue;
      }
      (*roles_[i] == CameraId::kThermal ? calib.thermal : calib.visible) = rig_.cameras[i].calibration;
    }
    estimator::SessionOptions options;
    options.reorder_window_ns = ToNanoseconds(params_.reorder_window_s);
    session_ = std::make_unique<estimator::FilterSession>(params_.estimator, calib, rig_.imu, Eigen::Vector3d::Zero(), 0.0,
                                                          options);
    session_->AddSink(this);
    ROS_INFO("murk_ros: filter started (visible %s, thermal %s)", calib.visible.enabled ? "on" : "off",
             calib.thermal.enabled ? "on" : "off");
    return true;
  }

  // Into the session once the filter has started.  Before, in stamp order
  // through the same window (a late image may start the filter, and the IMU
  // samples stamped after it must still follow it); the messages stamped
  // before the start are dropped.
  void Accept(SensorMessage msg) {
    if (session_) {
      session_->Push(std::move(msg));
      return;
    }
    before_start_.Push(std::move(msg));
    while (std::optional<SensorMessage> m = before_start_.Pop(/*flush=*/session_ != nullptr))
      if (session_ || StartFilter(StampOf(*m))) session_->Push(std::move(*m));
  }

  // The session's sink: the counts of what the filter was given, odometry
  // out, the control tick on IMU stamps.
  void OnMessage(const SensorMessage& m, const estimator::Ekf&) override {
    if (std::holds_alternative<ImuSample>(m)) ++imu_count_;
    else ++frames_[static_cast<std::size_t>(IndexOf(std::get<Image>(m).camera))];
  }
  void OnEstimate(const Odometry& o, const estimator::Ekf&) override { PublishOdometry(o); }
  void OnImu(const ImuSample& s, const estimator::Ekf&) override {
    if (s.t_ns - last_tick_ns_ >= ToNanoseconds(1.0 / params_.control.rate_hz)) ControlTick(s.t_ns);
  }
  void OnEvent(const estimator::FilterEvent& ev) override {
    ROS_INFO("murk_ros: filter %.3f %s", ToSeconds(ev.t_ns), ev.text.c_str());
  }

  void PublishOdometry(const Odometry& o) {
    nav_msgs::Odometry m;
    m.header.stamp = RosTime(o.t_ns);
    m.header.frame_id = params_.frames.world;
    m.child_frame_id = params_.frames.body;
    m.pose.pose.position.x = o.p_W_B.x();
    m.pose.pose.position.y = o.p_W_B.y();
    m.pose.pose.position.z = o.p_W_B.z();
    m.pose.pose.orientation.w = o.q_W_B.w();
    m.pose.pose.orientation.x = o.q_W_B.x();
    m.pose.pose.orientation.y = o.q_W_B.y();
    m.pose.pose.orientation.z = o.q_W_B.z();
    const Eigen::Matrix3d R = o.q_W_B.toRotationMatrix();
    const Eigen::Vector3d v_B = R.transpose() * o.v_W;
    m.twist.twist.linear.x = v_B.x();
    m.twist.twist.linear.y = v_B.y();
    m.twist.twist.linear.z = v_B.z();
    m.twist.twist.angular.x = o.omega_B.x();
    m.twist.twist.angular.y = o.omega_B.y();
    m.twist.twist.angular.z = o.omega_B.z();
    const Eigen::Matrix3d cov_v_B = R.transpose() * o.velocity_covariance * R;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        m.pose.covariance[static_cast<std::size_t>(6 * r + c)] = o.pose_covariance(r, c);
        if (r < 3 && c < 3) m.twist.covariance[static_cast<std::size_t>(6 * r + c)] = cov_v_B(r, c);
      }
    odometry_pub_.publish(m);

    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped t;
    t.header = m.header;
    t.child_frame_id = params_.frames.body;
    t.transform.translation.x = o.p_W_B.x();
    t.transform.translation.y = o.p_W_B.y();
    t.transform.translation.z = o.p_W_B.z();
    t.transform.rotation = m.pose.pose.orientation;
    tf.transforms.push_back(t);
    tf_pub_.publish(tf);
  }

  // The flight loop's control tick (harness/flight_loop.cc) on the
  // estimate: the guidance (controller/guidance.h) has the monitor decide
  // the mode and gives the MPC's command, or the hold or landing law's.
  void ControlTick(std::int64_t t) {
    const double dt = last_tick_ns_ > 0 ? ToSeconds(t - last_tick_ns_) : 1.0 / params_.control.rate_hz;
    last_tick_ns_ = t;
    const EstimateSnapshot seen = session_->Snapshot();
    const bool up = seen.initialized;
    const controller::FilterHealth health{t, up, seen.tracked_landmarks, seen.position_sigma_m, seen.resets};
    const controller::SafetyMonitor::Decision d = guidance_.Update(health, seen.odometry.State());
    for (const controller::SafetyEvent& ev : guidance_.TakeEvents())
      ROS_WARN("murk_ros: safety %s → %s: %s; %s", controller::ToString(ev.from), controller::ToString(ev.to),
               ev.cause.c_str(), ev.action.c_str());
    if (d.request_reinit) session_->Reinitialize(t);
    if (++tick_count_ % std::max(1, static_cast<int>(params_.control.rate_hz / 10.0)) == 0) PublishHealth(health);
    if (!up) return;  // no command before the filter is up

    const VehicleState state = session_->filter().Estimate().State();  // after a re-initialisation
    if (!goal_) goal_ = std::make_unique<HoverAt>(state.p_W_B, YawOf(state.q_W_B));
    const AttitudeThrustCommand c = guidance_.Command(t, state, [&] { return mpc_.Update(*goal_, 0.0, state, dt); });
    sensor_msgs::Joy j;
    j.header.stamp = RosTime(t);
    j.header.frame_id = params_.frames.body;
    const double max_thrust_N = 4.0 * vehicle_.rotor_thrust_max_N;
    j.axes = {static_cast<float>(c.roll_rad), static_cast<float>(c.pitch_rad),
              static_cast<float>(100.0 * c.thrust_N / max_thrust_N), static_cast<float>(c.yaw_rate_rad_s),
              static_cast<float>(kDjiThrustAngleYawRateFlag)};
    command_pub_.publish(j);
  }

  void PublishHealth(const controller::FilterHealth& h) {
    using diagnostic_msgs::DiagnosticStatus;
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = RosTime(h.t_ns);
    auto kv = [](const std::string& k, const std::string& v) {
      diagnostic_msgs::KeyValue p;
      p.key = k;
      p.value = v;
      return p;
    };
    DiagnosticStatus f;
    f.name = "murk: filter";
    f.hardware_id = "murk";
    const estimator::Ekf& ekf = session_->filter();
    const bool diverged = ekf.diverged();
    f.level = diverged ? DiagnosticStatus::ERROR : (h.initialized ? DiagnosticStatus::OK : DiagnosticStatus::WARN);
    f.message = diverged ? "diverged" : (h.initialized ? "tracking" : "initialising");
    f.values = {kv("initialized", h.initialized ? "true" : "false"), kv("diverged", diverged ? "true" : "false"),
                kv("resets", std::to_string(h.resets)), kv("tracked_landmarks", std::to_string(h.tracked_landmarks)),
                kv("position_sigma_m", std::to_string(h.position_sigma_m)),
                kv("features_inserted", std::to_string(ekf.inserted_total(0) + ekf.inserted_total(1))),
                kv("dropped_late", std::to_string(session_->dropped_late()))};
    DiagnosticStatus s;
    s.name = "murk: safety monitor";
    s.hardware_id = "murk";
    const controller::SafetyMode mode = guidance_.mode();
    s.level = mode == controller::SafetyMode::kNominal
                  ? DiagnosticStatus::OK
                  : (mode == controller::SafetyMode::kLanding ? DiagnosticStatus::ERROR : DiagnosticStatus::WARN);
    s.message = controller::ToString(mode);
    s.values = {kv("mode", controller::ToString(mode))};
    a.status = {f, s};
    health_pub_.publish(a);
  }

  NodeParams params_;
  RigFile rig_;
  VehicleSpec vehicle_;
  controller::LinearMpc mpc_;
  controller::Guidance guidance_;
  estimator::ReorderBuffer before_start_;  // messages before the filter starts, in stamp order
  std::unique_ptr<estimator::FilterSession> session_;
  std::unique_ptr<controller::Trajectory> goal_;
  std::vector<std::optional<CameraId>> roles_;  // per rig camera, from its first image
  std::vector<bool> excluded_;                  // rig cameras left out when the filter started
  std::optional<std::int64_t> first_imu_ns_;
  std::int64_t last_tick_ns_{0};
  int tick_count_{0};
  int imu_count_{0};
  std::array<int, kCameraCount> frames_{};
  ros::Publisher odometry_pub_, tf_pub_, health_pub_, command_pub_;
  std::vector<ros::Subscriber> subscribers_;
};

NodeParams LoadNodeParams(const std::string& file) {
  ConfigDocument doc = LoadConfigDocument(file);
  NodeParams p;
  ConfigReader::Read(doc, p);
  if (p.rig.path.empty()) throw ConfigError(file + ": rig: missing (the rig file: topics and calibration)");
  return p;
}

}  // namespace
}  // namespace murk::ros1

namespace {

constexpr const char* kUsage =
    "usage: murk_ros --config FILE   (or the private parameter ~config)\n"
    "  the filter, the safety monitor and the MPC on live ROS1 topics: subscribes to the rig\n"
    "  file's IMU and camera topics, publishes odometry, /tf, health and the DJI command\n"
    "  (docs/hardware.md, \"The ROS1 node\").  ROS remappings (name:=value) are taken.\n"
    "  exit codes: 0 done (the node was shut down), 2 bad input\n";

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "murk");  // takes the remappings out of argv; contacts no master
  std::string config;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (arg == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else {
      std::fprintf(stderr, "murk_ros: %s: unknown option (murk_ros --help)\n", arg.c_str());
      return 2;
    }
  }
  ros::NodeHandle nh, private_nh("~");
  if (config.empty()) private_nh.getParam("config", config);
  if (config.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    const murk::ros1::NodeParams params = murk::ros1::LoadNodeParams(config);
    const murk::drivers::RigFile rig = murk::drivers::ReadRigFile(params.rig.path);
    murk::ros1::Node node(nh, params, rig);
    ROS_INFO("murk_ros: %s: IMU %s, %zu camera(s)", config.c_str(), rig.imu_topic.name.c_str(), rig.cameras.size());
    ros::spin();
    std::fprintf(stderr, "%s\n", node.Summary().c_str());
  } catch (const murk::ConfigError& e) {
    std::fprintf(stderr, "murk_ros: %s\n", e.what());
    return 2;
  }
  return 0;
}
