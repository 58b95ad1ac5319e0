"""Checks what murk_ros published (a `rosbag record` of its topics) against
the played bag's ground truth.

The node's world frame is its start: position 0 and yaw 0 where the filter
initialised.  The truth is taken into that frame at the node's first
odometry stamp (the truth's position and yaw there, as `murk replay` starts
the filter), and the final position error is bounded.
  ros_node_check.py OUT_BAG INPUT_BAG
"""
import bisect
import math
import sys

import rosbag

# euroc_v1_01_micro (the vehicle stands still): measured 0.121 m after
# 3.7 s of odometry; twice that.
MAX_FINAL_POSITION_ERROR_M = 0.25
MAX_GRAVITY_ERROR_DEG = 1.0  # issue 19's bound, as tests/harness/replay_test.cc
MAX_TILT_RAD = 0.35  # controller/linear_mpc.h's default max_tilt_rad
MIN_ODOMETRY_RATE_HZ = 150.0  # IMU rate 200 Hz


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def up_in_body(q):
    """R_W_B^T e_z: the third row of R_W_B."""
    return (2 * (q.x * q.z - q.w * q.y), 2 * (q.y * q.z + q.w * q.x), 1 - 2 * (q.x * q.x + q.y * q.y))


def main(out_path, input_path):
    odom, joy, health = [], [], []
    with rosbag.Bag(out_path) as b:
        for topic, m, _ in b.read_messages():
            if topic == '/murk/odometry':
                odom.append(m)
            elif topic == '/dji_sdk/flight_control_setpoint_generic':
                joy.append(m)
            elif topic == '/murk/health':
                health.append(m)
    truth = []
    with rosbag.Bag(input_path) as b:
        for _, m, _ in b.read_messages(topics=['/murk/ground_truth']):
            truth.append(m)
    failures = []
    if len(odom) < 100:
        sys.exit(f'ros_node_check: only {len(odom)} odometry messages')
    t_odom = [m.header.stamp.to_sec() for m in odom]
    rate = (len(odom) - 1) / (t_odom[-1] - t_odom[0])
    t_truth = [m.header.stamp.to_sec() for m in truth]

    def truth_at(t):
        k = min(max(bisect.bisect_left(t_truth, t), 0), len(truth) - 1)
        return truth[k].pose.pose

    g0 = truth_at(t_odom[0])
    yaw0 = yaw_of(g0.orientation)
    c, s = math.cos(yaw0), math.sin(yaw0)

    def in_node_frame(p):
        dx, dy, dz = p.x - g0.position.x, p.y - g0.position.y, p.z - g0.position.z
        return (c * dx + s * dy, -s * dx + c * dy, dz)

    def error(m):
        e = m.pose.pose.position
        g = in_node_frame(truth_at(m.header.stamp.to_sec()).position)
        return math.dist((e.x, e.y, e.z), g)

    a, b = up_in_body(odom[0].pose.pose.orientation), up_in_body(g0.orientation)
    gravity_error = math.degrees(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(a, b))))))
    final_error = error(odom[-1])
    max_error = max(error(m) for m in odom)
    distance = sum(math.dist(in_node_frame(a.pose.pose.position), in_node_frame(b.pose.pose.position))
                   for a, b in zip(truth, truth[1:]) if t_odom[0] <= a.header.stamp.to_sec() <= t_odom[-1])
    print(f'ros_node_check: {len(odom)} odometry messages over {t_odom[-1] - t_odom[0]:.2f} s ({rate:.0f} Hz), '
          f'final position error {final_error:.3f} m, max {max_error:.3f} m, truth path {distance:.2f} m, '
          f'gravity error {gravity_error:.2f} deg; '
          f'{len(joy)} commands, {len(health)} health messages')
    if not final_error < MAX_FINAL_POSITION_ERROR_M:
        failures.append(f'final position error {final_error:.3f} m >= {MAX_FINAL_POSITION_ERROR_M} m')
    if not gravity_error < MAX_GRAVITY_ERROR_DEG:
        failures.append(f'gravity error {gravity_error:.2f} deg >= {MAX_GRAVITY_ERROR_DEG} deg')
    if rate < MIN_ODOMETRY_RATE_HZ:
        failures.append(f'odometry at {rate:.0f} Hz < {MIN_ODOMETRY_RATE_HZ} Hz')
    cov = odom[-1].pose.covariance
    if not all(cov[7 * i] > 0 for i in range(6)):
        failures.append(f'pose covariance diagonal not positive: {[cov[7 * i] for i in range(6)]}')
    if len(joy) < 50:
        failures.append(f'only {len(joy)} commands on /dji_sdk/flight_control_setpoint_generic')
    else:
        # EuRoC's body frame (its IMU's) is not a quadrotor's FLU frame, so
        # on this clip the MPC saturates: only the convention is checked.
        for j in joy:
            a = j.axes
            if (len(a) != 5 or int(a[4]) != 0x2A or not 0.0 <= a[2] <= 100.0 or abs(a[0]) > MAX_TILT_RAD + 1e-6 or
                    abs(a[1]) > MAX_TILT_RAD + 1e-6 or not math.isfinite(a[3])):
                failures.append(f'command axes {list(a)}: expected roll, pitch (|.| <= {MAX_TILT_RAD} rad), '
                                'thrust % in [0, 100], yaw rate (rad/s), flag 0x2A')
                break
    if not health or [s.name for s in health[-1].status] != ['murk: filter', 'murk: safety monitor']:
        failures.append('no health message with the filter and the safety monitor')
    else:
        values = {kv.key: kv.value for kv in health[-1].status[0].values}
        if values.get('initialized') != 'true' or values.get('diverged') != 'false':
            failures.append(f'filter health at the end: {values}')
    for f in failures:
        print('ros_node_check: FAIL:', f)
    sys.exit(1 if failures else 0)


if __name__ == '__main__':
    main(sys.argv[1], sys.argv[2])
