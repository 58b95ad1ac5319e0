#!/usr/bin/env bash
# tools/report.py on a tiny synthetic run folder: exit 0, a report.html with
# the metric groups, no null cells, the safety event and the frame grid; on a
# folder without metrics.json: exit non-zero and one line naming the file.
#   report_test.sh SOURCE_DIR
set -u
src="$1"
report="$src/tools/report.py"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0
check() { # name, then a command that succeeds when the behaviour holds
  local name="$1"; shift
  if "$@"; then echo "ok   $name"; passed=$((passed + 1)); else echo "FAIL $name"; failures=$((failures + 1)); fi
}

run="$tmp/run"; mkdir -p "$run/frames"
cat > "$run/metrics.json" <<'EOF'
{"scenario": "synthetic", "seed": 3, "status": "ok", "state_source": "estimate",
 "tracking_rmse_m": 0.0123456, "landed": false, "plan_time_s": null, "path_length_m": null,
 "ate_rmse_m": 0.02, "diverged": false, "mpc_ms_p99": 0.15, "mpc_fallbacks": null,
 "threads": 2, "cpu_s_per_sim_s": {"estimator": 0.3, "total": 1.2},
 "safety_events": [{"time_s": 0.015, "cause": "clearance below 0.3 m", "action": "hold"}]}
EOF
cat > "$run/control.csv" <<'EOF'
#timestamp [ns],p_ref_x [m],p_ref_y [m],p_ref_z [m],p_x [m],p_y [m],p_z [m],roll_cmd [rad],pitch_cmd [rad],yaw_rate_cmd [rad s^-1],thrust_cmd [N],armed
0,0,0,1,0,0,1,0,0,0,31.4,1
10000000,0.1,0,1,0.09,0,1,0,0,0,31.4,1
20000000,0.2,0,1,0.19,0,1,0,0,0,31.4,1
EOF
cat > "$run/groundtruth.csv" <<'EOF'
#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]
0,0,0,1,1,0,0,0,0,0,0,0,0,0,0,0,0
10000000,0.09,0,1,1,0,0,0,9,0,0,0,0,0,0,0,0
20000000,0.19,0,1,1,0,0,0,10,0,0,0,0,0,0,0,0
EOF
cat > "$run/estimator.csv" <<'EOF'
#timestamp [ns],camera,suspended,tracked_visible,tracked_thermal,active_visible,active_thermal,inserted_visible,inserted_thermal,rejected,d_optimality,update_ms,p_x [m],p_y [m],p_z [m],q_w,q_x,q_y,q_z,v_x [m s^-1],v_y [m s^-1],v_z [m s^-1],sigma_p_x [m],sigma_p_y [m],sigma_p_z [m],error_p [m],nees_p
0,visible,0,5,0,5,0,5,0,0,1e-5,2,0,0,1,1,0,0,0,0,0,0,0.01,0.01,0.01,0,0
10000000,thermal,0,0,20,0,20,0,20,0,2e-5,2,0.1,0,1,1,0,0,0,9,0,0,0.02,0.02,0.02,0.01,0.5
20000000,visible,0,4,0,4,0,0,0,0,3e-5,2,0.2,0,1,1,0,0,0,10,0,0,0.03,0.03,0.03,0.01,0.4
EOF
printf '# timestamp tx ty tz qx qy qz qw\n0 0 0 1 0 0 0 1\n0.02 0.2 0 1 0 0 0 1\n' > "$run/estimate.tum"
/usr/bin/python3 - "$run/frames" <<'PY'
import sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
for name in ("visible_0000.010", "thermal_0000.010", "mask_visible_0000.010"):
    plt.imsave(f"{sys.argv[1]}/{name}.png", np.tile(np.linspace(0, 1, 8), (6, 1)), cmap="gray")
PY

/usr/bin/python3 "$report" "$run" >"$tmp/stdout" 2>"$tmp/stderr"; code=$?
page="$run/report.html"
check exit_0 [ "$code" -eq 0 ]
check report_html [ -s "$page" ]
check figures test -s "$run/flight.png" -a -s "$run/tracking.png" -a -s "$run/estimator.png"
check no_null_cells bash -c "! grep -qiE '<td>(None|null)' '$page'"
check null_keys_hidden bash -c "! grep -qE 'plan_time_s|path_length_m|mpc_fallbacks' '$page'"
check safety_event grep -qF "clearance below 0.3 m" "$page"
check state_source grep -qF "<b>estimate</b>" "$page"
for group in Flight Estimator Control Performance; do
  check "group_$group" grep -qF "<h3>$group</h3>" "$page"
done
check units grep -qF "0.01235 m" "$page"
check frames grep -qF 'src="frames/thermal_0000.010.png"' "$page"
check mask_overlay grep -qF 'alt="mask_visible"' "$page"
[ "$code" -eq 0 ] || cat "$tmp/stderr"

# No metrics.json: non-zero exit, one line on stderr that names the file.
rm "$run/metrics.json"
/usr/bin/python3 "$report" "$run" >/dev/null 2>"$tmp/stderr"; code=$?
check missing_metrics test "$code" -ne 0 -a "$(wc -l < "$tmp/stderr")" -eq 1
check missing_metrics_named grep -qF "$run/metrics.json" "$tmp/stderr"
echo "     missing metrics.json: $(cat "$tmp/stderr")"

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
