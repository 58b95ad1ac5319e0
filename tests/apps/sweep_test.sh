#!/usr/bin/env bash
# `murk sweep` on local processes, on short half-resolution mine flights:
# a 2 x 2 grid with its sweep.csv, sweep.json, heat map and report; a sweep
# killed mid-run and rerun flies every run exactly once; bad input exits 2
# with one line before any run, and writes nothing.
#   sweep_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; src="$2"
py=/usr/bin/python3
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; failures=$((failures + 1)); }
sweep() { MURK_BINARY="$murk" "$py" "$src/tools/sweep.py" "$@"; }
scenario="$src/scenarios/mine_dust.yaml"
short=(--set-file "$src/tests/data/half_resolution.yaml" --set duration_s=3 --set output.frames_every_s=0)
grid=(--grid estimator.entropy_mask.enabled=true,false --grid obscurants.dust.enabled=true,false)

sweep "$scenario" "${grid[@]}" --seeds 1 --jobs 2 --out "$tmp/s" "${short[@]}" >"$tmp/out" 2>"$tmp/err"
code=$?
if [ $code -eq 0 ] && [ -f "$tmp/s/report.html" ] && [ -f "$tmp/s/heatmap.png" ] && [ -f "$tmp/s/metrics.png" ]; then
  ok "a 2 x 2 sweep with its report:"; sed 's/^/     /' "$tmp/out"
else
  fail "sweep exit $code"; cat "$tmp/err" "$tmp/out"
fi
"$py" - "$tmp/s" <<'PY' && ok "sweep.csv and sweep.json agree with the run folders" || fail "sweep.csv / sweep.json"
import csv, json, os, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
assert [(r["estimator.entropy_mask.enabled"], r["obscurants.dust.enabled"]) for r in rows] == [
    ("true", "true"), ("true", "false"), ("false", "true"), ("false", "false")], rows
for r in rows:
    m = json.load(open(os.path.join(out, r["folder"], "metrics.json")))
    assert r["status"] == m["status"] == "ok" and r["seed"] == "1" and r["exit_code"] == "0", r
    assert float(r["final_position_error_m"]) == m["final_position_error_m"]
    assert float(r["cpu_s_per_sim_s.total"]) == m["cpu_s_per_sim_s"]["total"]
    # drift is null (an empty cell) when the truth moved under 1 m, as in these 3 s flights
    assert (r["drift_percent"] == "") == (m["drift_percent"] is None) == (m["distance_m"] < 1.0), r
    assert float(r["run_seconds"]) > 0
s = json.load(open(os.path.join(out, "sweep.json")))
assert s["grid"] == {"estimator.entropy_mask.enabled": ["true", "false"], "obscurants.dust.enabled": ["true", "false"]}
assert len(s["settings"]) == 4
for st, r in zip(s["settings"], rows):
    for metric in ("ate_rmse_m", "nees_position_mean", "final_position_error_m", "estimator_cpu_fraction"):
        assert st[metric]["n"] == 1 and st[metric]["median"] == float(r[metric]), (metric, st[metric], r[metric])
    assert st["drift_percent"]["n"] == (r["drift_percent"] != "")
    assert st["statuses"] == {"ok": 1}
# Dust changes what the camera sees: the flights differ (in what the filter
# inserted or where it ended; on 3 s either may coincide).
figures = lambda r: (r["features_inserted"], r["ate_rmse_m"], r["final_position_error_m"])
assert figures(rows[0]) != figures(rows[1]), (figures(rows[0]), figures(rows[1]))
html = open(os.path.join(out, "report.html")).read()
assert "heatmap.png" in html and "metrics.png" in html and html.count("<tr>") == 5
PY

# Killed mid-run (SIGKILL: no clean-up of its own), then rerun: each of the
# six runs is flown exactly once.
MURK_BINARY="$murk" "$py" "$src/tools/sweep.py" "$scenario" "${grid[@]}" --seeds 1 --jobs 1 --out "$tmp/k" \
  "${short[@]}" >/dev/null 2>"$tmp/k.err" &
driver=$!
for _ in $(seq 600); do [ -n "$(ls -d "$tmp"/k/runs/*/seed-1 2>/dev/null)" ] && break; sleep 0.1; done
sleep 1
kill -KILL $driver; wait $driver 2>/dev/null
sleep 1
first="$(ls -d "$tmp"/k/runs/*/seed-1 2>/dev/null)"
n_first="$(echo "$first" | grep -c .)"
stamps="$(for f in $first; do stat -c %Y "$f/metrics.json"; done)"
leftover="$(pgrep -f -- "--out $tmp/k/runs" | wc -l)"
sweep "$scenario" "${grid[@]}" --seeds 1 --jobs 1 --out "$tmp/k" "${short[@]}" \
 >/dev/null 2>"$tmp/k2.err"
code=$?
after="$(for f in $first; do stat -c %Y "$f/metrics.json"; done)"
total="$(ls -d "$tmp"/k/runs/*/seed-1 | wc -l)"
partials="$(ls -d "$tmp"/k/runs/*/*.partial-* 2>/dev/null | wc -l)"
logs="$(ls "$tmp"/k/runs/*/seed-1/murk.log | wc -l)"
if [ $code -eq 0 ] && [ "$n_first" -ge 1 ] && [ "$n_first" -lt 4 ] && [ "$leftover" -eq 0 ] && [ "$stamps" = "$after" ] &&
   [ "$total" -eq 4 ] && [ "$partials" -eq 0 ] && [ "$logs" -eq 4 ] &&
   head -2 "$tmp/k2.err" | grep -q "sweep: $n_first of 4 runs done, 0 running"; then
  ok "killed after $n_first of 4 runs (no flight outlived it), the rerun flew the other $((4 - n_first)) and kept the first"
else
  fail "kill and rerun: exit $code, first $n_first, leftover $leftover, total $total, partials $partials, logs $logs"
  cat "$tmp/k2.err"
fi

expect_bad() { # name, expected stderr substring, args...
  local name="$1" want="$2"; shift 2
  sweep "$scenario" --out "$tmp/bad_$name" "$@" >/dev/null 2>"$tmp/err"
  local code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -qF -- "$want" "$tmp/err" && [ ! -e "$tmp/bad_$name" ]; then
    ok "$name: $(cat "$tmp/err")"
  else
    fail "$name: exit $code"; cat "$tmp/err"
  fi
}
expect_bad unknown_key "estimator.entropy_mask.enable: unknown key" --seeds 1 --grid estimator.entropy_mask.enable=true,false
expect_bad bad_value "control.controller: invalid choice 'lqr'" --seeds 1 --grid control.controller=mpc,lqr
expect_bad empty_grid "--grid obscurants.fog.visibility_m=: an empty value" --seeds 1 --grid obscurants.fog.visibility_m=
expect_bad empty_value "--grid obscurants.fog.visibility_m=3,,5: an empty value" --seeds 1 --grid obscurants.fog.visibility_m=3,,5
expect_bad twice "--grid: a key is given twice" --seeds 1 --grid duration_s=2,3 --grid duration_s=4
expect_bad bad_seeds "--seeds 3-1: the range 3-1 runs backwards" --seeds 3-1 --grid duration_s=2,3
expect_bad no_grid "the following arguments are required: --grid" --seeds 1
exit $((failures > 0))
