#!/usr/bin/env bash
# The murk program on bad input: exit code 2, exactly one line on stderr that
# names the file, the line and the key, and no run folder.  Then a good run
# writes a complete folder and exits 0.
#   cli_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; src="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0
head="world:
  environment: $src/models/worlds/flat_ground.xml
  vehicle: $src/models/vehicles/m100.yaml"

source "$(dirname "${BASH_SOURCE[0]}")/refusal_check.sh"

expect_bad() { # name, expected stderr substring, scenario text, [extra args]
  local name="$1" want="$2" text="$3"; shift 3
  printf '%s\n' "$text" > "$tmp/$name.yaml"
  "$murk" run "$tmp/$name.yaml" --out "$tmp/out_$name" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  check_refusal "$name" "$want" $? "$tmp/stderr" "$tmp/out_$name"
}

expect_bad unknown_key "unknown_key.yaml:6: sensors.imu.rate_hzz: unknown key" "$head
sensors:
  imu:
    rate_hzz: 200"
expect_bad wrong_type "wrong_type.yaml:5: control.rate_hz: expected a number, got 'fast'" "$head
control:
  rate_hz: fast"
expect_bad missing_model "missing_model.yaml:2: world.environment: file not found" "world:
  environment: nowhere.xml
  vehicle: $src/models/vehicles/m100.yaml"
expect_bad negative_rate "negative_rate.yaml:6: sensors.imu.rate_hz: must be > 0, got -200" "$head
sensors:
  imu:
    rate_hz: -200"
expect_bad broken_yaml "broken_yaml.yaml:5: YAML syntax error" "$head
mission: {waypoints: ["
expect_bad bad_set "--set control.controller: control.controller: invalid choice 'lqr'" "$head" --set control.controller=lqr
printf '# an overlay\ncontrol.controller: lqr\n' > "$tmp/overlay.yaml"
expect_bad bad_set_file "overlay.yaml:2: control.controller: invalid choice 'lqr'" "$head" --set-file "$tmp/overlay.yaml"
expect_bad missing_set_file "--set-file $tmp/nowhere.yaml: no such file" "$head" --set-file "$tmp/nowhere.yaml"
expect_bad bad_seed "--set seed: seed: expected a non-negative integer, got '-3'" "$head" --seed -3
expect_bad mistyped_section "--set sensrs.imu.rate_hz: sensrs: unknown key" "$head" --set sensrs.imu.rate_hz=100

# --help on every command and subcommand: exit 0, its own usage on stdout.
for cmd in run trials sweep tune render mask bench "bench calibrate" "bench compare" replay eval identify \
           "calibrate intrinsics" "calibrate stereo" "calibrate imu" "calibrate imu-noise" fidelity; do
  # shellcheck disable=SC2086
  "$murk" $cmd --help >"$tmp/stdout" 2>"$tmp/stderr"; code=$?
  if [ $code -eq 0 ] && head -1 "$tmp/stdout" | grep -q "^usage: murk $cmd " && [ ! -s "$tmp/stderr" ]; then
    passed=$((passed+1)); echo "ok   help: murk $cmd"
  else
    failures=$((failures+1)); echo "FAIL help: murk $cmd --help: exit $code"; head -3 "$tmp/stdout" "$tmp/stderr"
  fi
done
"$murk" -h >"$tmp/stdout" 2>&1; code=$?
if [ $code -eq 0 ] && [ "$(grep -c "murk " "$tmp/stdout")" -ge 16 ]; then passed=$((passed+1)); echo "ok   help: murk -h"
else failures=$((failures+1)); echo "FAIL help: murk -h: exit $code"; fi
"$murk" frob --help >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 2 ] && head -1 "$tmp/stderr" | grep -q "unknown command frob"; then passed=$((passed+1)); echo "ok   help: unknown command"
else failures=$((failures+1)); echo "FAIL help: murk frob --help: exit $code"; fi
# An unreachable goal (inside a machine of the obstacle hall): exit 2, one line.
"$murk" run "$src/scenarios/shop_plan.yaml" --out "$tmp/out_unreachable" \
  --set 'mission.goal.position_m=[7.0, 7.5, 1.5]' >/dev/null 2>"$tmp/stderr"; code=$?
check_refusal unreachable_goal "planning from (2.00, 7.50, 1.50) to (7.00, 7.50, 1.50): the goal is inside an obstacle" \
  $code "$tmp/stderr" "$tmp/out_unreachable"
# A scenario file that does not exist.
"$murk" run "$tmp/nonexistent.yaml" >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/stderr")" -eq 1 ]; then passed=$((passed+1)); echo "ok   no_file: $(cat "$tmp/stderr")"; else failures=$((failures+1)); echo "FAIL no_file"; fi

# A good run: exit 0 and a complete folder.
"$murk" run "$src/scenarios/hover.yaml" --out "$tmp/good" >"$tmp/stdout" 2>"$tmp/stderr"; code=$?
if [ $code -eq 0 ] && [ -f "$tmp/good/metrics.json" ] && grep -q '"status": "ok"' "$tmp/good/metrics.json" &&
   [ -z "$(ls -d "$tmp"/good.partial* 2>/dev/null)" ]; then
  passed=$((passed+1)); echo "ok   good_run"
else
  failures=$((failures+1)); echo "FAIL good_run: exit $code"; cat "$tmp/stderr"
fi
# The same folder again: refused, exit 2, the first run untouched.
"$murk" run "$src/scenarios/hover.yaml" --out "$tmp/good" >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 2 ] && grep -q "already exists" "$tmp/stderr" && [ -f "$tmp/good/imu.csv" ]; then
  passed=$((passed+1)); echo "ok   existing_out"
else
  failures=$((failures+1)); echo "FAIL existing_out: exit $code"
fi

# murk render, headless: every image of the snapshot, and no run folder on bad input.
"$murk" render "$src/scenarios/shop_fog.yaml" --time 0.5 --out "$tmp/snap" >/dev/null 2>"$tmp/stderr"; code=$?
ok=1
for f in visible.png thermal_raw.png thermal.png depth.png dust_label.png sheet.png; do
  [ -s "$tmp/snap/$f" ] || ok=0
done
if [ $code -eq 0 ] && [ $ok -eq 1 ]; then passed=$((passed+1)); echo "ok   render"; else
  failures=$((failures+1)); echo "FAIL render: exit $code"; cat "$tmp/stderr"; fi
"$murk" render "$src/scenarios/hover.yaml" --time 0.5 --out "$tmp/snap2" >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 2 ] && grep -q "no cameras" "$tmp/stderr" && [ ! -e "$tmp/snap2" ]; then
  passed=$((passed+1)); echo "ok   render_without_cameras: $(cat "$tmp/stderr")"; else
  failures=$((failures+1)); echo "FAIL render_without_cameras: exit $code"; fi

# murk mask: both cameras' pictures and mask.json.  On the mine at 3 s the
# dust has risen: the label sees it and the baseline has corners the dust
# made; the mask keeps fewer, in the window and over the flight.
"$murk" mask "$src/scenarios/mine_dust.yaml" --time 3 --out "$tmp/mask" >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 0 ] && [ -s "$tmp/mask/mask_visible.png" ] && [ -s "$tmp/mask/mask_thermal.png" ] &&
   /usr/bin/python3 - "$tmp/mask/mask.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
v = j["visible"]
keys = ["corners_masked", "corners_unmasked", "dust_corner_fraction_masked", "dust_corner_fraction_unmasked",
        "dust_caused_fraction_masked", "dust_caused_fraction_unmasked"]
ok = all(k in j[cam] for cam in ("visible", "thermal") for k in keys)
ok = ok and v["dust_caused_corners_unmasked"] > 0 and v["dust_corners_unmasked"] > 0
ok = ok and v["dust_caused_corners_masked"] < v["dust_caused_corners_unmasked"]
ok = ok and v["dust_caused_corners_masked"] <= v["corners_masked"]
f = v["flight"]  # every frame up to T, the window's among them
counts = ["corners_masked", "corners_unmasked", "dust_corners_masked", "dust_corners_unmasked",
          "dust_caused_corners_masked", "dust_caused_corners_unmasked"]
ok = ok and all(f[k] >= v[k] for k in counts) and f["corners_masked"] > v["corners_masked"]
ok = ok and f["dust_caused_corners_masked"] < f["dust_caused_corners_unmasked"]
print("visible: dust-made corners %d of %d unmasked, %d of %d masked" % (
    v["dust_caused_corners_unmasked"], v["corners_unmasked"], v["dust_caused_corners_masked"], v["corners_masked"]))
sys.exit(0 if ok else 1)
PY
then passed=$((passed+1)); echo "ok   mask"; else
  failures=$((failures+1)); echo "FAIL mask: exit $code"; cat "$tmp/stderr"; fi
"$murk" mask "$src/scenarios/mine_dust.yaml" --time 3 --out "$tmp/mask" >/dev/null 2>"$tmp/stderr"; code=$?
if [ $code -eq 2 ] && grep -q "already exists" "$tmp/stderr" && [ -s "$tmp/mask/mask.json" ]; then
  passed=$((passed+1)); echo "ok   mask_existing_out: $(cat "$tmp/stderr")"; else
  failures=$((failures+1)); echo "FAIL mask_existing_out: exit $code"; fi

# murk replay on bad input: one line naming the folder or key, exit 2, no folder.
mkdir -p "$tmp/not_a_dataset"
for args in "$tmp/not_a_dataset|no imu0/ folder" "$tmp/nowhere|not a dataset folder" \
            "$tmp/not_a_dataset --set estimator.ekf.max_landmark=3|estimator.ekf.max_landmark: unknown key"; do
  want="${args#*|}"; read -r -a argv <<< "${args%%|*}"
  "$murk" replay "${argv[@]}" --out "$tmp/replay_out" >/dev/null 2>"$tmp/stderr"; code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/stderr")" -eq 1 ] && grep -qF "$want" "$tmp/stderr" && [ ! -e "$tmp/replay_out" ]; then
    passed=$((passed+1)); echo "ok   replay: $(cat "$tmp/stderr")"
  else
    failures=$((failures+1)); echo "FAIL replay ${argv[*]}: exit $code"; cat "$tmp/stderr"
  fi
done

# murk bench compare: each common figure's new/old, costs above 1.2x marked
# slower, a rate that fell marked slower too; it always exits 0.  Bad
# files: exit 2, one line.
printf '{"real_time_factor": 1.5, "cpu_thermal_formation": 0.2, "cpu_total": 1.0, "threads": 2, "gone_ms": 3}\n' > "$tmp/old.json"
printf '{"real_time_factor": 1.0, "cpu_thermal_formation": 0.5, "cpu_total": 1.1, "threads": 2, "new_ms": 4}\n' > "$tmp/new.json"
"$murk" bench compare "$tmp/old.json" "$tmp/new.json" >"$tmp/stdout" 2>"$tmp/stderr"; code=$?
if [ $code -eq 0 ] && grep -qE '^cpu_thermal_formation +0.2 +0.5 +2.500  slower$' "$tmp/stdout" &&
   grep -qE '^real_time_factor +1.5 +1 +0.667  slower$' "$tmp/stdout" && grep -qE '^cpu_total +1 +1.1 +1.100$' "$tmp/stdout" &&
   grep -qE '^gone_ms .*\(gone\)$' "$tmp/stdout" && grep -qE '^new_ms +\(new\) +4$' "$tmp/stdout"; then
  passed=$((passed+1)); echo "ok   bench_compare"
else
  failures=$((failures+1)); echo "FAIL bench_compare: exit $code"; cat "$tmp/stdout" "$tmp/stderr"
fi
printf '{"a": "fast"}\n' > "$tmp/bad.json"
for args in "$tmp/nowhere.json|nowhere.json: cannot read" "$tmp/bad.json|bad.json: a: expected a number"; do
  want="${args#*|}"
  "$murk" bench compare "$tmp/old.json" "${args%%|*}" >/dev/null 2>"$tmp/stderr"; code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/stderr")" -eq 1 ] && grep -qF "$want" "$tmp/stderr"; then
    passed=$((passed+1)); echo "ok   bench_compare: $(cat "$tmp/stderr")"
  else
    failures=$((failures+1)); echo "FAIL bench_compare ${args%%|*}: exit $code"; cat "$tmp/stderr"
  fi
done

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
