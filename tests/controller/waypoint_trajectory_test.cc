#include "controller/waypoint_trajectory.h"

#include <gtest/gtest.h>

namespace murk::controller {
namespace {

MissionParams Square() {
  MissionParams m;
  m.cruise_speed_mps = 1.0;
  m.waypoints = {{{0, 0, 1.5}, 5.0}, {{4, 0, 1.5}, 1.0}, {{4, 4, 1.5}, 0.0}};
  return m;
}

TEST(WaypointTrajectory, DerivativesMatchFiniteDifferences) {
  const WaypointTrajectory traj(Eigen::Vector3d(0, 0, 0.3), Square());
  const double h = 1e-5;
  for (double t = 0.05; t < traj.duration_s(); t += 0.37) {
    const TrajectoryPoint p = traj.Sample(t), lo = traj.Sample(t - h), hi = traj.Sample(t + h);
    EXPECT_TRUE(((hi.p_W - lo.p_W) / (2 * h)).isApprox(p.v_W, 1e-5) || p.v_W.norm() < 1e-6) << t;
    EXPECT_LT(((hi.v_W - lo.v_W) / (2 * h) - p.a_W).norm(), 1e-5) << t;
    EXPECT_LT(((hi.a_W - lo.a_W) / (2 * h) - p.j_W).norm(), 1e-4) << t;
  }
}

TEST(WaypointTrajectory, PeakSpeedIsTheCruiseSpeedAndSegmentsStartAndEndAtRest) {
  const WaypointTrajectory traj(Eigen::Vector3d(0, 0, 0.3), Square());
  double peak = 0.0;
  for (double t = 0.0; t <= traj.duration_s(); t += 0.001) peak = std::max(peak, traj.Sample(t).v_W.norm());
  EXPECT_NEAR(peak, 1.0, 1e-4);
  // Take-off 1.2 m, hold 5 s, 4 m, hold 1 s, 4 m, then landing 1.2 m.
  EXPECT_NEAR(traj.duration_s(), 1.875 * (1.2 + 4 + 4 + 1.2) + 6.0, 1e-9);
  EXPECT_TRUE(traj.Sample(1.875 * 1.2 + 2.0).p_W.isApprox(Eigen::Vector3d(0, 0, 1.5)));
  EXPECT_EQ(traj.Sample(1.875 * 1.2 + 2.0).v_W.norm(), 0.0);  // holding
  EXPECT_TRUE(traj.end_W().isApprox(Eigen::Vector3d(4, 4, 0.3)));
  EXPECT_TRUE(traj.Sample(traj.duration_s() + 10).p_W.isApprox(traj.end_W()));
}

TEST(WaypointTrajectory, WithoutLandingEndsAtTheLastWaypoint) {
  MissionParams m = Square();
  m.land = false;
  const WaypointTrajectory traj(Eigen::Vector3d(0, 0, 0.3), m);
  EXPECT_TRUE(traj.end_W().isApprox(Eigen::Vector3d(4, 4, 1.5)));
}

TEST(WaypointTrajectory, TurnsToEachWaypointsHeadingTheShortWayAtTheCruiseYawRate) {
  MissionParams m;
  m.yaw_rad = 3.0;
  m.cruise_yaw_rate_rad_s = 0.5;
  // Up 1 m and turn by +0.4 rad; turn on the spot to 3 - 0.4 + ... across ±π.
  m.waypoints = {{{0, 0, 1.0}, 1.0, 0.4}, {{0, 0, 1.0}, 1.0, -0.4}};
  const WaypointTrajectory traj(Eigen::Vector3d(0, 0, 0.0), m);
  // The take-off is as long as its climb (1.875 s) or its turn (1.5 s);
  // the turn on the spot 1.875·0.8 / 0.5 = 3 s; then the landing.
  EXPECT_NEAR(traj.duration_s(), 1.875 + 1.0 + 3.0 + 1.0 + 1.875, 1e-9);
  EXPECT_NEAR(traj.Sample(0.0).yaw_rad, 3.0, 1e-12);
  EXPECT_NEAR(traj.Sample(2.5).yaw_rad, 3.4 - 2 * M_PI, 1e-12);  // past π: wrapped
  EXPECT_NEAR(traj.Sample(6.0).yaw_rad, 2.6, 1e-12);
  EXPECT_NEAR(traj.Sample(100.0).yaw_rad, 2.6, 1e-12);  // landed with the last heading
  double peak_rate = 0.0, last = traj.Sample(0.0).yaw_rad;
  for (double t = 0.001; t <= traj.duration_s(); t += 0.001) {
    const double yaw = traj.Sample(t).yaw_rad;
    peak_rate = std::max(peak_rate, std::abs(std::remainder(yaw - last, 2 * M_PI)) / 0.001);
    last = yaw;
  }
  EXPECT_NEAR(peak_rate, 0.5, 1e-3);
}

}  // namespace
}  // namespace murk::controller
