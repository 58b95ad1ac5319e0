#!/usr/bin/env bash
# murk calibrate on the simulator's own recordings (half resolution, as EuRoC
# datasets), against the truth the recordings' sensor.yaml files carry:
#   calibrate stereo on scenarios/calib_target.yaml: the visible-thermal
#     rotation within 0.2 deg and translation within 2 mm (the cameras stamp
#     2 and 15 ms late: their frames pair by exposure; at full resolution the
#     bound is 0.1 deg, a half-resolution pixel spans twice the angle);
#   calibrate imu on scenarios/calib_imu.yaml: each camera's rotation to the
#     IMU within 0.2 deg and time offset within 0.25 ms (visible 2 ms, thermal
#     15 ms; a gyro half a physics step behind the rendered poses, 0.5 ms,
#     fails).  The recordings have the bolometer's lag off: it delays the
#     thermal image (with τ = 10 ms, calibrate imu finds 20.2 ms for the
#     true 15 ms, the delay a filter should then use), and the method is
#     checked against a known truth.
#   calibrate_sim_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; root="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
target="$root/models/targets/aprilgrid_6x6.yaml"
record() { # scenario, folder
  if ! "$murk" run "$root/scenarios/$1.yaml" --set-file "$root/tests/data/half_resolution.yaml" \
       --set sensors.thermal.time_constant_s=0 --record euroc --out "$2" >"$2.log" 2>&1; then
    cat "$2.log"; exit 1
  fi
}
failures=0
record calib_target "$tmp/board"
sensor() { echo "$tmp/board/dataset/mav0/$1/sensor.yaml"; }
if ! "$murk" calibrate stereo "$tmp/board/dataset" --cameras cam0,cam1 --target "$target" \
     --reference "$(sensor cam0),$(sensor cam1)" --out "$tmp/stereo" >"$tmp/stereo.log" 2>&1; then
  cat "$tmp/stereo.log"; failures=$((failures + 1))
else
  /usr/bin/python3 - "$tmp/stereo/calibration.json" <<'PY' || failures=$((failures + 1))
import json, math, sys
j = json.load(open(sys.argv[1]))
t, ref = j["translation_m"], j["reference_translation_m"]
dt_mm = 1e3 * math.dist(t, ref)
angle = j["reference_rotation_error_deg"]
ok = angle < 0.2 and dt_mm < 2.0
print(f"{'ok  ' if ok else 'FAIL'} stereo: rotation {angle:.4f} deg off, translation {dt_mm:.3f} mm off, "
      f"{j['synchronised_frames']} synchronised frames")
sys.exit(0 if ok else 1)
PY
fi
record calib_imu "$tmp/run"
for cam in cam0 cam1; do
  if ! "$murk" calibrate imu "$tmp/run/dataset" --camera "$cam" --target "$target" \
       --reference "$tmp/run/dataset/mav0/$cam/sensor.yaml" --out "$tmp/$cam" >"$tmp/$cam.log" 2>&1; then
    cat "$tmp/$cam.log"; failures=$((failures + 1)); continue
  fi
  /usr/bin/python3 - "$tmp/$cam/calibration.json" "$tmp/$cam/sensor.yaml" <<'PY' || failures=$((failures + 1))
import json, re, sys
j = json.load(open(sys.argv[1]))
ref = j["reference"]
rotation, offset_ms = ref["rotation_error_deg"], 1e3 * ref["time_offset_error_s"]
shift = float(re.search(r"^timeshift_cam_imu: (\S+)$", open(sys.argv[2]).read(), re.M).group(1))
ok = rotation < 0.2 and abs(offset_ms) < 0.25 and abs(shift + j["time_offset_s"]) < 1e-9
print(f"{'ok  ' if ok else 'FAIL'} {j['camera']}: rotation {rotation:.4f} deg off, time offset "
      f"{1e3 * j['time_offset_s']:.3f} ms ({offset_ms:+.3f} ms off the true {1e3 * ref['time_offset_s']:.1f} ms), "
      f"{j['frames_used']} poses, sensor.yaml timeshift_cam_imu {shift:+.6f} s")
sys.exit(0 if ok else 1)
PY
done
# The calibration a scenario's filter can fly on (sensors.calibration).
if ! "$murk" run "$root/scenarios/calib_imu.yaml" --set-file "$root/tests/data/half_resolution.yaml" --check \
     --set "sensors.calibration.visible=$tmp/cam0/sensor.yaml" --set "sensors.calibration.thermal=$tmp/cam1/sensor.yaml" \
     >"$tmp/check.log" 2>&1; then
  echo "FAIL the calibrate imu sensor.yaml files do not load as sensors.calibration:"; cat "$tmp/check.log"
  failures=$((failures + 1))
fi
exit $failures
