#!/usr/bin/env bash
# murk replay writes a report like a flight's: report.html with replay.png
# (path, landmarks, time offset), sample frames with their tracked patches
# and masks, and each reset with its cause.  On the real handheld RealSense
# clip as given (no reset), and with the time offsets' prior narrowed to
# the simulated rig's 10 ms, where it resets as the walk starts, about
# 2.3 s after the data begin: metrics.json lists the reset as {t, cause},
# the replay re-initialises in motion after it, and the report shows it.
# Skipped, and says so, without MURK_DATA_DIR's clip.
#   replay_report_test.sh MURK DATA_DIR
set -u
murk="$1" data="$2/realsense_handheld_25s"
[ -d "$data" ] || { echo "skipped: $data not found (set MURK_DATA_DIR)"; exit 77; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0
check() { # name, then a command that succeeds when the behaviour holds
  local name="$1"; shift
  if "$@"; then echo "ok   $name"; passed=$((passed + 1)); else echo "FAIL $name"; failures=$((failures + 1)); fi
}
json() { /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

"$murk" replay "$data" --set estimator.ekf.init_duration_s=0.5 --out "$tmp/ok" > "$tmp/ok.out" 2>&1
check exit_0 [ $? -eq 0 ]
check report [ -f "$tmp/ok/report.html" ]
check replay_png grep -qF 'src="replay.png"' "$tmp/ok/report.html"
check replay_png_file [ -s "$tmp/ok/replay.png" ]
check frames grep -qE 'src="frames/visible_[0-9]+\.[0-9]+\.png"' "$tmp/ok/report.html"
check mask_overlay grep -qF 'alt="mask_visible"' "$tmp/ok/report.html"
check no_resets [ "$(json "$tmp/ok/metrics.json" "len(m['reset_events'])")" = 0 ]
check printed_path grep -qF '"extent_m"' "$tmp/ok.out"

"$murk" replay "$data" --set estimator.ekf.init_duration_s=0.5 --set estimator.ekf.time_offset_sigma_s=0.01 \
  --out "$tmp/reset" > "$tmp/reset.out" 2>&1
check reset_listed [ "$(json "$tmp/reset/metrics.json" "len(m['reset_events']) == m['resets'] >= 1")" = True ]
check reset_cause [ "$(json "$tmp/reset/metrics.json" "'established landmarks' in m['reset_events'][0]['cause']")" = True ]
check reset_time [ "$(json "$tmp/reset/metrics.json" "1.0 < m['reset_events'][0]['t'] < 25.0")" = True ]
check reinitialised [ "$(json "$tmp/reset/metrics.json" "m['reinitializations'] == m['resets']")" = True ]
check reinit_logged grep -qF "in-air re-initialisation" "$tmp/reset/estimator.log"
check report_resets grep -qF "<h2>Resets</h2>" "$tmp/reset/report.html"
check printed_reset grep -qE "reset at [0-9.]+ s: fewer than" "$tmp/reset.out"
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
