#!/usr/bin/env bash
# `murk tune` on short half-resolution mine flights: a study of four trials
# over an int, a log-float and a choice, killed after its first trial and
# resumed from its SQLite storage (the interrupted trial goes on, nothing is
# flown twice); best.yaml applies with --set-file; every objective metric is
# a figure a flight writes; bad input exits 2 with one line before any run.
#   tune_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; src="$2"
py=/usr/bin/python3
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; failures=$((failures + 1)); }
scenario="$src/scenarios/mine_dust.yaml"
short=(--set-file "$src/tests/data/half_resolution.yaml" --set duration_s=3 --set output.frames_every_s=0)
cat >"$tmp/space.yaml" <<'YAML'
- {key: estimator.ekf.max_landmarks, type: int, low: 12, high: 30}
- {key: estimator.ekf.mahalanobis_gate, type: float, low: 4.0, high: 20.0, log: true}
- {key: estimator.entropy_mask.enabled, type: choice, choices: [true, false]}
YAML
study=("$scenario" --space "$tmp/space.yaml" --objective final_position_error_m:median --trials 4 --seeds 1-2 --jobs 2
       --out "$tmp/t" "${short[@]}")

MURK_BINARY="$murk" "$py" "$src/tools/tune.py" "${study[@]}" >/dev/null 2>"$tmp/err1" &
driver=$!
count_trials() { # state → how many trials of the study are in it
  "$py" - "$tmp/t/study.db" "$1" <<'PY' 2>/dev/null || echo 0
import sqlite3, sys
db = sqlite3.connect("file:%s?mode=ro" % sys.argv[1], uri=True)
print(db.execute("select count(*) from trials where state = ?", (sys.argv[2],)).fetchone()[0])
PY
}
for _ in $(seq 900); do [ "$(count_trials COMPLETE)" -ge 1 ] && break; sleep 0.2; done
kill -KILL $driver; wait $driver 2>/dev/null
sleep 1
"$py" - "$tmp/t" >"$tmp/before.json" <<'PY'
import json, optuna, sys
optuna.logging.set_verbosity(optuna.logging.WARNING)
s = optuna.load_study(study_name="murk", storage="sqlite:///%s/study.db" % sys.argv[1])
print(json.dumps([{"number": t.number, "state": t.state.name, "params": t.params} for t in s.trials]))
PY
flights_before="$(ls -d "$tmp"/t/runs/*/seed-* 2>/dev/null | wc -l)"
MURK_BINARY="$murk" "$py" "$src/tools/tune.py" "${study[@]}" >"$tmp/out2" 2>"$tmp/err2"
code=$?
"$py" - "$tmp/t" "$tmp/before.json" "$flights_before" <<'PY' && ok "killed and resumed: $(cat "$tmp/t/resumed.txt")" || { fail "resume (exit $code)"; cat "$tmp/err2"; }
import glob, json, os, sys
import optuna
optuna.logging.set_verbosity(optuna.logging.WARNING)
out, before, flights_before = sys.argv[1], json.load(open(sys.argv[2])), int(sys.argv[3])
s = optuna.load_study(study_name="murk", storage="sqlite:///%s/study.db" % out)
after = [{"number": t.number, "state": t.state.name, "params": t.params} for t in s.trials]
assert len(after) == 4 and all(t["state"] in ("COMPLETE", "PRUNED") for t in after), after
assert 1 <= sum(t["state"] == "COMPLETE" for t in before) and len(before) < 4 + 1, before
running = [t["number"] for t in before if t["state"] == "RUNNING"]
for b in before:  # the trials before the kill are the same trials, the running ones finished
    a = after[b["number"]]  # (a trial killed while it was being suggested got the rest of its setting)
    assert all(a["params"].get(k) == v for k, v in b["params"].items()), (a, b)
    assert b["state"] == "RUNNING" or a["state"] == b["state"], (a, b)
assert all(len(a["params"]) == 3 for a in after), after  # every trial flew a whole setting
# Each setting's flights are there once: per setting, the seeds it was flown on.
flown = sorted(glob.glob(os.path.join(out, "runs", "p-*", "seed-*")))
expected = {(json.dumps(t.params, sort_keys=True), a) for t in s.trials for a in t.user_attrs if a.startswith("seed_")}
assert len({json.dumps(t.params, sort_keys=True) for t in s.trials}) == 4, "a setting was asked twice"
assert len(flown) == len(expected) and not glob.glob(os.path.join(out, "runs", "*", "*.partial-*")), (flown, expected)
st = json.load(open(os.path.join(out, "study.json")))
complete = [t for t in st["trials"] if t["state"] == "COMPLETE"]
best = min(complete, key=lambda t: t["value"])
assert st["best_value"] == best["value"] and st["best_params"] == best["params"] and st["best_trial"] == best["number"]
for t in complete:  # a trial's value is the median of its seeds' final error (drift is null under 1 m: these flights are 3 s)
    vals = sorted(t["seeds"].values())
    assert abs(t["value"] - (vals[0] + vals[1]) / 2) < 1e-12, t
for name in ("history.png", "importance.png", "report.html", "best.yaml"):
    assert os.path.getsize(os.path.join(out, name)) > 0, name
open(os.path.join(out, "resumed.txt"), "w").write(
    "%d trials before the kill (%s), %d flights then and %d in all; best trial %d, final error %.4f m" % (
        len(before), ", ".join("trial %d %s" % (t["number"], t["state"].lower()) for t in before), flights_before,
        len(flown), st["best_trial"], st["best_value"]))
PY
if "$murk" run "$scenario" --check --set-file "$tmp/t/best.yaml" >/dev/null 2>"$tmp/err3" &&
   grep -q "^estimator.ekf.max_landmarks: [0-9]*$" "$tmp/t/best.yaml"; then
  ok "best.yaml applies with --set-file: $(grep -v '^#' "$tmp/t/best.yaml" | tr '\n' ' ')"
else
  fail "best.yaml"; cat "$tmp/err3" "$tmp/t/best.yaml"
fi
"$py" - "$src/tools" "$tmp"/t/runs/p-*/seed-1/metrics.json <<'PY' && ok "every objective is a figure of metrics.json" || fail "objectives"
import json, sys
sys.path.insert(0, sys.argv[1])
import tune
m = json.load(open(sys.argv[2]))
missing = [o for o in tune.OBJECTIVES if o not in m or not isinstance(m[o], (int, float, type(None)))]
assert not missing, missing
# drift is null under 1 m of flight (this one is 3 s); the others are figures.
unset = [o for o in tune.OBJECTIVES if m[o] is None and not (o == "drift_percent" and m["distance_m"] < 1.0)]
assert not unset, unset
PY

# A kill between a trial's ask and its last suggestion leaves a RUNNING trial
# with part of a setting: the resumed study draws the rest, it does not fly
# the scenario's defaults for them (which once became best.yaml's empty setting).
cp -r "$tmp/t" "$tmp/p"
"$py" - "$tmp/p" <<'PY'
import optuna, sys
optuna.logging.set_verbosity(optuna.logging.WARNING)
s = optuna.load_study(study_name="murk", storage="sqlite:///%s/study.db" % sys.argv[1])
s.ask().suggest_int("estimator.ekf.max_landmarks", 12, 30)
PY
MURK_BINARY="$murk" "$py" "$src/tools/tune.py" "${study[@]}" --trials 5 --out "$tmp/p" >/dev/null 2>"$tmp/err4"
code=$?
"$py" - "$tmp/p" <<'PY' && ok "a trial killed mid-suggestion is completed: $(cat "$tmp/p/partial.txt")" || { fail "partial trial (exit $code)"; cat "$tmp/err4"; }
import glob, optuna, os, sys
optuna.logging.set_verbosity(optuna.logging.WARNING)
s = optuna.load_study(study_name="murk", storage="sqlite:///%s/study.db" % sys.argv[1])
t = s.trials[4]
assert len(s.trials) == 5 and t.state.name in ("COMPLETE", "PRUNED") and len(t.params) == 3, s.trials
assert all(len([l for l in open(f) if not l.startswith("#")]) == 3
           for f in glob.glob(os.path.join(sys.argv[1], "runs", "p-*", "setting.yaml")))
open(os.path.join(sys.argv[1], "partial.txt"), "w").write("trial 4 %s with %s" % (t.state.name.lower(), t.params))
PY

expect_bad() { # name, expected stderr substring, space file text, args...
  local name="$1" want="$2"; shift 2
  printf '%s\n' "$1" >"$tmp/space_$name.yaml"; shift
  MURK_BINARY="$murk" "$py" "$src/tools/tune.py" "$scenario" --space "$tmp/space_$name.yaml" --trials 2 --seeds 1 \
    --out "$tmp/bad_$name" "$@" >/dev/null 2>"$tmp/err"
  local code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -qF -- "$want" "$tmp/err" && [ ! -e "$tmp/bad_$name" ]; then
    ok "$name: $(cat "$tmp/err")"
  else
    fail "$name: exit $code"; cat "$tmp/err"
  fi
}
good='- {key: estimator.ekf.max_landmarks, type: int, low: 12, high: 30}'
expect_bad unknown_key "space_unknown_key.yaml:2: estimator.ekf.max_landmark: unknown key" \
  "$(printf '%s\n%s' "$good" '- {key: estimator.ekf.max_landmark, type: int, low: 1, high: 3}')" --objective drift_percent
expect_bad empty_range "space_empty_range.yaml:1: high: an empty range: low 4.0 is not below high 4.0" \
  '- {key: estimator.ekf.mahalanobis_gate, type: float, low: 4.0, high: 4.0}' --objective drift_percent
expect_bad out_of_range "space_out_of_range.yaml:1: estimator.ekf.max_landmarks" \
  '- {key: estimator.ekf.max_landmarks, type: int, low: -5, high: 3}' --objective drift_percent
expect_bad missing_key "space_missing_key.yaml:1: key: missing" '- {type: int, low: 1, high: 3}' --objective drift_percent
expect_bad bad_type "space_bad_type.yaml:1: type: invalid choice 'real'" \
  '- {key: estimator.ekf.max_landmarks, type: real, low: 1, high: 3}' --objective drift_percent
expect_bad no_choices "space_no_choices.yaml:1: choices: expected a non-empty list" \
  '- {key: estimator.entropy_mask.enabled, type: choice, choices: []}' --objective drift_percent
expect_bad bad_objective "--objective drift: unknown metric" "$good" --objective drift
expect_bad bad_aggregate "unknown aggregate 'mean'" "$good" --objective drift_percent:mean
expect_bad unreachable "--scheduler tcp://127.0.0.1:9: no Dask scheduler answers" "$good" --objective drift_percent \
  --scheduler tcp://127.0.0.1:9
exit $((failures > 0))
