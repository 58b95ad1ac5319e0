#!/usr/bin/env bash
# murk_ros on live ROS1 topics, end to end: a real roscore on 127.0.0.1 (a
# free port), the node, `rosbag play` of a bag and `rosbag record` of what
# the node publishes; tests/apps/ros_node_check.py then checks the
# odometry against the bag's ground truth and the command and health topics.
# The bag: `euroc`, made from the real EuRoC clip (tests/drivers/euroc_to_bag.cc;
# the vehicle stands still), or `sim`, recorded from a short half-resolution
# mine_dust flight (murk run --record bag: both cameras, take-off and climb).
#   ros_node_test.sh euroc|sim MURK_ROS EUROC_TO_BAG MURK SOURCE_DIR DATA_DIR
# Everything it starts is stopped by PID on exit.  Without the EuRoC clip
# the euroc case says it skipped (exit 77, ctest's SKIP_RETURN_CODE).
set -euo pipefail
source_kind="$1" node="$2" convert="$3" murk="$4" src="$5" data="${6:-${MURK_DATA_DIR:-$5/../shared/data}}"
if [ "$source_kind" = euroc ] && [ ! -d "$data/euroc_v1_01_micro" ]; then
  echo "skipped: $data/euroc_v1_01_micro not found (set MURK_DATA_DIR)"
  exit 77
fi
tmp="$(mktemp -d)"
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT

if [ "$source_kind" = sim ]; then
  "$murk" run "$src/scenarios/mine_dust.yaml" --set-file "$src/tests/data/half_resolution.yaml" \
    --set duration_s=8 --set output.video=false --record bag --out "$tmp/run" >/dev/null
  mv "$tmp/run/dataset" "$tmp/bag"
  topics=(/vectornav/IMU /camera/image_raw /flir_boson/image_raw)
else
  "$convert" "$data/euroc_v1_01_micro" "$tmp/bag" --skip-before-truth
  topics=(/vectornav/IMU /camera/image_raw)
fi

port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$tmp/ros_home" ROS_LOG_DIR="$tmp/ros_log"
roscore -p "$port" >"$tmp/roscore.log" 2>&1 &
pids+=($!)
master_up() { /usr/bin/python3 -c 'import rosgraph, sys; sys.exit(0 if rosgraph.is_master_online() else 1)'; }
for _ in $(seq 100); do master_up && break; sleep 0.2; done
master_up || { cat "$tmp/roscore.log"; echo "ros_node_test: roscore did not come up on port $port"; exit 1; }

cat >"$tmp/node.yaml" <<YAML
rig: bag/rig.yaml
YAML
"$node" --config "$tmp/node.yaml" >"$tmp/node.log" 2>&1 &
node_pid=$!
pids+=($node_pid)
rosbag record -q -O "$tmp/out.bag" /murk/odometry /murk/health /dji_sdk/flight_control_setpoint_generic /tf \
  __name:=murk_test_record >"$tmp/record.log" 2>&1 &
record_pid=$!
pids+=($record_pid)

# Both subscribed (the master lists them) before the bag plays.
subscribed() {
  /usr/bin/python3 - <<'PY'
import rosgraph, sys
_, subs, _ = rosgraph.Master('/murk_test').getSystemState()
subs = dict(subs)
ok = '/murk' in subs.get('/vectornav/IMU', []) and '/murk_test_record' in subs.get('/murk/odometry', [])
sys.exit(0 if ok else 1)
PY
}
for _ in $(seq 100); do subscribed && break; sleep 0.2; done
subscribed || { cat "$tmp/node.log" "$tmp/record.log"; echo "ros_node_test: the node or the recorder did not subscribe"; exit 1; }

# The sensors only: the EuRoC clip's truth spans the whole sequence (145 s).
rosbag play -q -d 1 "$tmp/bag/murk.bag" --topics "${topics[@]}" >"$tmp/play.log" 2>&1
sleep 2  # the last messages through the node and into the recording
kill -INT "$node_pid" "$record_pid"
wait "$node_pid" || { cat "$tmp/node.log"; echo "ros_node_test: murk_ros failed"; exit 1; }
wait "$record_pid" || true
grep 'murk_ros:' "$tmp/node.log" | tail -3
for _ in $(seq 50); do [ -f "$tmp/out.bag" ] && break; sleep 0.1; done
/usr/bin/python3 "$src/tests/apps/ros_node_check.py" "$tmp/out.bag" "$tmp/bag/murk.bag"
