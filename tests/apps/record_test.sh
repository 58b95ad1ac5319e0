#!/usr/bin/env bash
# Recording and replay round trip: a short half-resolution mine_dust flight
# with --record FORMAT, replayed with murk replay, gives the flight's
# estimate row for row (bit-identical text) up to the last recorded image,
# where a replay ends; an EuRoC recording opens in an independent reader
# (euroc_reader.py: csv, PyYAML, Pillow).  Bad recording options exit 2
# with one line and leave no folder.
#   record_test.sh MURK_BINARY SOURCE_DIR FORMAT...
set -u
murk="$1"; src="$2"; shift 2
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0
half=(--set-file "$src/tests/data/half_resolution.yaml" --set duration_s=8 --set output.video=false)
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

for format in "$@"; do
  a="$tmp/$format-A" b="$tmp/$format-B"
  if ! "$murk" run "$src/scenarios/mine_dust.yaml" "${half[@]}" --record "$format" --out "$a" >/dev/null 2>"$tmp/err"; then
    fail "$format: the recording flight failed: $(tail -1 "$tmp/err")"; continue
  fi
  case "$format" in
    euroc) data="$a/dataset"
           /usr/bin/python3 "$src/tests/apps/euroc_reader.py" "$data" || fail "euroc: the independent reader" ;;
    bag)   data="$a/dataset/murk.bag" ;;
  esac
  if ! "$murk" replay "$data" --out "$b" >/dev/null 2>"$tmp/err"; then
    fail "$format: replay failed: $(tail -1 "$tmp/err")"; continue
  fi
  # Row for row over the replay's rows; the flight's rows past them lie
  # within one visible frame (0.05 s) of the replay's end.
  /usr/bin/python3 - "$a/estimate.tum" "$b/estimate.tum" <<'PY' || fail "$format: the estimates differ"
import sys
a = [l for l in open(sys.argv[1]) if not l.startswith("#")]
b = [l for l in open(sys.argv[2]) if not l.startswith("#")]
same = sum(1 for x, y in zip(a, b) if x == y)
tail = float(a[-1].split()[0]) - float(b[-1].split()[0])
print(f"estimate: {len(b)} replayed rows, {same} identical; the flight's last {len(a) - len(b)} rows ({tail:.3f} s) after the last image")
sys.exit(0 if len(b) > 1000 and same == len(b) and 0 <= tail <= 0.05 else 1)
PY
  # The replay writes the flight's estimator keys (one scorer): every key
  # but its own five is the flight's, with the same null rules; those
  # against the truth are there in both, those against the simulator's own
  # calibration only in the flight.
  /usr/bin/python3 - "$a/metrics.json" "$b/metrics.json" <<'PY' || fail "$format: the replay's metrics keys are not the flight's"
import json, sys
flight, replay = (json.load(open(f)) for f in sys.argv[1:3])
own = {"source", "start_stamp_ns", "status", "cameras", "ground_truth"}
missing = sorted(k for k in replay if k not in own and k not in flight)
truth = ["final_position_error_m", "max_position_error_m", "ate_rmse_m", "distance_m", "drift_percent",
         "nees_position_mean", "gravity_error_deg", "estimator_ms_p99", "time_offset_ms_thermal"]
sim_only = ["time_offset_error_ms_thermal", "extrinsic_rotation_error_deg_visible", "landmark_pixel_error_p50_visible",
            "landmark_inverse_depth_error_p50"]
unset = [k for k in truth if flight.get(k) is None or replay.get(k) is None] + \
        [k for k in sim_only if flight.get(k) is None or replay.get(k, 0) is not None]
print(f"metrics: {len(replay) - len(own)} estimator keys in the replay, missing from the flight: {missing}, "
      f"null where they should not be (or set where they should be null): {unset}")
sys.exit(0 if not missing and not unset and len(replay) - len(own) > 30 else 1)
PY
done

# A damaged recording: exit 2, one line naming the file (and line or key),
# no output folder.  Each case damages a fresh copy of the EuRoC recording.
bad_replay() { # name, expected stderr text, command damaging "$d"
  local name="$1" want="$2" damage="$3" d="$tmp/bad-$1"
  cp -r "$tmp/euroc-A/dataset" "$d"
  (cd "$d/mav0" && eval "$damage")
  "$murk" replay "$d" --out "$tmp/out-$name" >/dev/null 2>"$tmp/err"
  local code=$?
  if [ $code -ne 2 ] || [ "$(wc -l < "$tmp/err")" -ne 1 ] || ! grep -qF -- "$want" "$tmp/err" || [ -e "$tmp/out-$name" ]; then
    fail "replay $name: exit $code: $(cat "$tmp/err")"
  else echo "ok   replay $name: $(cat "$tmp/err")"; fi
  rm -rf "$d"
}
if [ -d "$tmp/euroc-A/dataset" ]; then
  bad_replay missing_camera_folder "cam0/data/" 'rm -rf cam0/data'
  bad_replay wrong_png_depth "expected a single-channel 16-bit image" \
    'f=$(sed -n 3p cam1/data.csv | cut -d, -f2); cp "cam0/data/$(sed -n 2p cam0/data.csv | cut -d, -f2)" "cam1/data/$f"'
  bad_replay non_monotonic_stamps "imu0/data.csv:4: time stamps must increase" \
    'sed -i "3{h;d};4{G}" imu0/data.csv'
  bad_replay broken_sensor_yaml "cam1/sensor.yaml: intrinsics: missing" 'sed -i "/^intrinsics:/d" cam1/sensor.yaml'
  bad_replay bad_yaml_syntax "cam0/sensor.yaml:" 'echo "rate_hz: [20" >> cam0/sensor.yaml'
fi

# Bad options: one line, exit 2, no folder.
"$murk" run "$src/scenarios/mine_dust.yaml" --record tape --out "$tmp/bad" >"$tmp/out" 2>"$tmp/err"
code=$?
if [ $code -ne 2 ] || [ "$(wc -l < "$tmp/err")" -ne 1 ] || ! grep -q "output.record" "$tmp/err" || [ -e "$tmp/bad" ]; then
  fail "--record tape: exit $code: $(cat "$tmp/err")"
else echo "ok   --record tape: $(cat "$tmp/err")"; fi
"$murk" replay "$src/tests" --calib "$tmp/rig.yaml" --out "$tmp/bad" >"$tmp/out" 2>"$tmp/err"
code=$?
if [ $code -ne 2 ] || [ "$(wc -l < "$tmp/err")" -ne 1 ] || [ -e "$tmp/bad" ]; then
  fail "replay --calib on a folder: exit $code: $(cat "$tmp/err")"
else echo "ok   replay --calib on a folder: $(cat "$tmp/err")"; fi

[ $failures -eq 0 ] && echo "record: all passed" || { echo "record: $failures failed"; exit 1; }
