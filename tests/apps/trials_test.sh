#!/usr/bin/env bash
# `murk trials` end to end on short half-resolution mine flights (2 arms ×
# 2 seeds): trials.json's blocks, the report, a rerun that skips finished
# runs, bad input (exit 2, one line, nothing written); and `murk eval` on a
# run's files gives the run's own ate_rmse_m.
#   trials_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; src="$2"
py=/usr/bin/python3
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; failures=$((failures + 1)); }
half=(--set "sensors.visible.intrinsics={width: 322, height: 241, fx: 227.5, fy: 227.5, cx: 160.75, cy: 120.25, k1: -0.08, k2: 0.02, p1: 0.0, p2: 0.0}"
      --set "sensors.thermal.intrinsics={width: 320, height: 256, fx: 382.5, fy: 382.5, cx: 159.75, cy: 127.75, k1: -0.05, k2: 0.0, p1: 0.0, p2: 0.0}"
      --set duration_s=6 --set output.frames_every_s=3)
trials() { MURK_BINARY="$murk" "$py" "$src/tools/trials.py" "$@"; }

trials "$src/scenarios/mine_dust.yaml" --seeds 1-2 --jobs 2 --out "$tmp/t" "${half[@]}" >"$tmp/out" 2>"$tmp/err"
code=$?
if [ $code -eq 0 ] && [ -f "$tmp/t/report.html" ] && [ -f "$tmp/t/features.png" ] && [ -f "$tmp/t/dopt.png" ]; then
  ok "trials ran: $(grep -c . "$tmp/out") summary lines"
else
  fail "trials exit $code"; cat "$tmp/err" "$tmp/out"
fi
"$py" - "$tmp/t/trials.json" <<'PY' && ok "trials.json has arms, runs, ANOVA and Kruskal-Wallis blocks" || fail "trials.json"
import json, sys
t = json.load(open(sys.argv[1]))
arms = t["arms"]
assert [a["setting"] for a in arms] == [{"estimator.entropy_mask.enabled": "true"}, {"estimator.entropy_mask.enabled": "false"}], arms
for a in arms:
    assert len(a["runs"]) == 2 and a["median_features_inserted"] > 0, a
    for r in a["runs"]:
        assert r["status"] == "ok", r
        assert r["features_inserted"] == r["features_inserted_visible"] + r["features_inserted_thermal"] > 0
        assert r["track_length"]["median"] >= 1 and sum(r["track_length"]["histogram"]["counts"]) == r["track_length"]["count"]
        assert len(r["dopt"]["t_s"]) == len(r["dopt"]["dopt"]) >= 8 and all(d > 0 for d in r["dopt"]["dopt"])
        for k in ("final_position_error_m", "ate_rmse_m", "nees_position_mean"):
            assert r[k] >= 0, k
        # drift is null when the truth moved under 1 m (a 6 s flight's).
        assert r["drift_percent"] is None if r["distance_m"] < 1.0 else r["drift_percent"] >= 0, r
        assert isinstance(r["safety_events"], list)
for metric in ("features_inserted", "track_length"):
    an, kw = t["anova"][metric], t["kruskal"][metric]
    assert an["df_between"] == 1 and an["df_within"] == 2 and an["F"] >= 0 and 0 <= an["p"] <= 1, an
    assert kw["H"] >= 0 and 0 <= kw["p"] <= 1, kw
# The mask changes what is inserted: the arms differ.
assert arms[0]["runs"][0]["features_inserted"] != arms[1]["runs"][0]["features_inserted"]
PY

# A rerun skips the finished runs: no run folder is touched.
stamp="$(stat -c %Y "$tmp/t/estimator.entropy_mask.enabled=true/seed-1/metrics.json")"
sleep 1
trials "$src/scenarios/mine_dust.yaml" --seeds 1-2 --jobs 2 --out "$tmp/t" "${half[@]}" >"$tmp/out2" 2>"$tmp/err2"
if [ $? -eq 0 ] && grep -q "4 of 4 runs done, 0 running" "$tmp/err2" && ! grep -q "3 of 4" "$tmp/err2" &&
   [ "$(stat -c %Y "$tmp/t/estimator.entropy_mask.enabled=true/seed-1/metrics.json")" = "$stamp" ]; then
  ok "a rerun skips the finished runs"
else
  fail "rerun"; cat "$tmp/err2"
fi
# A rerun with other settings into the same folder is refused.
trials "$src/scenarios/mine_dust.yaml" --seeds 1-2 --out "$tmp/t" --set duration_s=6 >/dev/null 2>"$tmp/err3"
[ $? -eq 2 ] && [ "$(wc -l < "$tmp/err3")" -eq 1 ] && grep -q "made by another experiment" "$tmp/err3" &&
  ok "other settings refused: $(cat "$tmp/err3")" || { fail "other settings"; cat "$tmp/err3"; }

expect_bad() { # name, expected stderr substring, args...
  local name="$1" want="$2"; shift 2
  trials "$src/scenarios/mine_dust.yaml" --out "$tmp/bad_$name" "$@" >/dev/null 2>"$tmp/err"
  local code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -qF -- "$want" "$tmp/err" && [ ! -e "$tmp/bad_$name" ]; then
    ok "$name: $(cat "$tmp/err")"
  else
    fail "$name: exit $code"; cat "$tmp/err"
  fi
}
expect_bad unknown_key "estimator.entropy_mask.enable: unknown key" --seeds 1-2 --compare estimator.entropy_mask.enable=true,false
expect_bad bad_value "control.controller: invalid choice 'lqr'" --seeds 1 --compare control.controller=mpc,lqr
expect_bad one_value "expected two or more distinct values" --seeds 1 --compare estimator.entropy_mask.enabled=true
expect_bad bad_seeds "--seeds 3-1: the range 3-1 runs backwards" --seeds 3-1
expect_bad no_seeds "the following arguments are required: --seeds"

# murk eval on the run's own files gives its ate_rmse_m (to 1e-6 m).
run="$tmp/t/estimator.entropy_mask.enabled=true/seed-1"
"$murk" eval --gt "$run/groundtruth.tum" --est "$run/estimate.tum" --align posyaw --json "$tmp/eval.json" \
  --plot "$tmp/eval.png" >"$tmp/eval.out" 2>"$tmp/eval.err"
code=$?
"$py" - "$run/metrics.json" "$tmp/eval.json" <<'PY' && [ $code -eq 0 ] && [ -s "$tmp/eval.png" ] &&
import json, sys
m, e = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert abs(m["ate_rmse_m"] - e["ate"]["rmse"]) < 1e-6, (m["ate_rmse_m"], e["ate"]["rmse"])
assert e["pairs"] > 500 and e["rpe"]["pairs"] == e["pairs"] - 1, e
for k in ("rmse", "mean", "median", "max", "std"):
    assert e["ate"][k] >= 0
assert e["ate"]["max"] >= e["ate"]["rmse"] >= e["ate"]["mean"] > 0
print("run ate_rmse_m %.9f, murk eval %.9f" % (m["ate_rmse_m"], e["ate"]["rmse"]))
PY
  ok "murk eval agrees with the run: $(head -2 "$tmp/eval.out" | tail -1)" || { fail "eval"; cat "$tmp/eval.out" "$tmp/eval.err"; }
"$murk" eval --gt "$tmp/none.tum" --est "$run/estimate.tum" >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "none.tum: cannot read" "$tmp/err" &&
  ok "eval, missing file: $(cat "$tmp/err")" || { fail "eval missing file"; cat "$tmp/err"; }
"$murk" eval --gt "$run/groundtruth.tum" --est "$run/estimate.tum" --align affine >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "expected none, posyaw, se3 or sim3" "$tmp/err" && ok "eval, bad --align" || fail "eval bad align"
echo "$failures failures"
[ $failures -eq 0 ]
