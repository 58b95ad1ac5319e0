#!/usr/bin/env bash
# `murk sweep` and `murk tune` on a real Dask cluster on loopback: a
# scheduler and two workers (`dask scheduler`, `dask worker`, Debian's
# python3-distributed), every port of theirs on 127.0.0.1, stopped by PID.
# The sweep's flights (half resolution, 3 s) give the same metrics as the
# same sweep on local processes (--jobs 2); the workers send the run
# folders' small files back; an unreachable scheduler is refused before any
# run.
#   dask_test.sh MURK_BINARY SOURCE_DIR
set -u
murk="$1"; src="$2"
py=/usr/bin/python3
tmp="$(mktemp -d)"
pids=()
# Workers first, then the scheduler; a process that SIGTERM does not end in
# 5 s is killed (a worker told to stop while its scheduler closes can hang).
cleanup() {
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${pids[i]}" 2>/dev/null
  done
  wait 2>/dev/null; rm -rf "$tmp"
}
trap cleanup EXIT
failures=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; failures=$((failures + 1)); }
drive() { MURK_BINARY="$murk" "$py" "$src/tools/$1.py" "${@:2}"; }
short=(--set-file "$src/tests/data/half_resolution.yaml" --set duration_s=3 --set output.frames_every_s=0)

cd "$tmp"
dask scheduler --host 127.0.0.1 --port 0 --dashboard-address 127.0.0.1:0 \
  --scheduler-file "$tmp/scheduler.json" >"$tmp/scheduler.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -s "$tmp/scheduler.json" ] && break; sleep 0.3; done
address="$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["address"])' "$tmp/scheduler.json" 2>/dev/null)"
case "$address" in tcp://127.0.0.1:*) ok "scheduler at $address";; *) fail "no scheduler: $(tail -3 "$tmp/scheduler.log")"; exit 1;; esac
for i in 1 2; do
  dask worker "$address" --host 127.0.0.1 --dashboard-address 127.0.0.1:0 --nthreads 1 --no-nanny \
    --local-directory "$tmp/worker$i" >"$tmp/worker$i.log" 2>&1 &
  pids+=($!)
done
"$py" - "$address" <<'PY' || { fail "the workers did not join"; exit 1; }
import sys, time
from distributed import Client
c = Client(sys.argv[1], timeout="10s")
for _ in range(100):
    if len(c.scheduler_info()["workers"]) == 2:
        sys.exit(0)
    time.sleep(0.3)
sys.exit(1)
PY
# Every listening socket of the three processes is on 127.0.0.1.
listening="$(ss -ltnpH 2>/dev/null | grep -E "pid=($(IFS='|'; echo "${pids[*]}"))," | awk '{print $4}')"
count="$(echo "$listening" | grep -c .)"
if [ "$count" -ge 5 ] && ! echo "$listening" | grep -qv '^127\.0\.0\.1:'; then
  ok "$count listening sockets (scheduler, 2 workers, their dashboards), all on 127.0.0.1"
else
  fail "listening sockets: $listening"
fi

grid=(--grid estimator.entropy_mask.enabled=true,false --seeds 1-2)
drive sweep "$src/scenarios/mine_dust.yaml" "${grid[@]}" --scheduler "$address" --out "$tmp/dask" "${short[@]}" \
  >"$tmp/dask.out" 2>"$tmp/dask.err"
[ $? -eq 0 ] && ok "sweep on Dask: $(grep -c '^  ' "$tmp/dask.out") table lines" || { fail "sweep on Dask"; cat "$tmp/dask.err"; }
drive sweep "$src/scenarios/mine_dust.yaml" "${grid[@]}" --jobs 2 --out "$tmp/local" "${short[@]}" \
  >/dev/null 2>"$tmp/local.err"
[ $? -eq 0 ] && ok "the same sweep on 2 local processes" || { fail "local sweep"; cat "$tmp/local.err"; }
"$py" - "$tmp/dask" "$tmp/local" "$src/tools" <<'PY' && ok "identical metric columns in both sweep.csv files" || fail "sweep.csv differ"
import csv, os, sys
sys.path.insert(0, sys.argv[3])
import engines
dask, local = [list(csv.DictReader(open(os.path.join(d, "sweep.csv")))) for d in sys.argv[1:3]]
assert len(dask) == len(local) == 4, (len(dask), len(local))
columns = [c for c in dask[0] if not engines.is_timing(c) and c != "folder"]
assert "drift_percent" in columns and "features_inserted" in columns and len(columns) > 30, columns
for a, b in zip(dask, local):
    assert a["status"] == "ok", a
    diff = {c: (a[c], b.get(c)) for c in columns if a[c] != b.get(c)}
    assert not diff, diff
workers = {r["host"] for r in dask}
assert len(workers) == 2 and all(w.startswith("tcp://127.0.0.1:") for w in workers), workers
def files(folder):
    return {os.path.relpath(os.path.join(b, n), folder): os.path.getsize(os.path.join(b, n))
            for b, _, names in os.walk(folder) for n in names}
for r in dask:  # what came back: the files up to the limit; the larger ones listed
    got, there = files(os.path.join(sys.argv[1], r["folder"])), files(os.path.join(sys.argv[2], r["folder"]))
    small = {f for f, size in there.items() if size <= engines.FETCH_LIMIT_BYTES}
    large = set(there) - small
    extra = {"engine.json", "murk.log"} | ({"left_on_worker.txt"} if large else set())
    assert set(got) == small | extra, (set(got) ^ (small | extra))
    assert {"metrics.json", "config.yaml", "report.html", "flight.png"} <= set(got), got
    if large:
        left = {line.split()[0] for line in open(os.path.join(sys.argv[1], r["folder"], "left_on_worker.txt"))
                if not line.startswith("#")}
        assert left == large, (left, large)
print("  workers used:", ", ".join(sorted(workers)))
PY

# Tune on the same cluster: two trials of one seed.
printf -- '- {key: estimator.ekf.max_landmarks, type: int, low: 15, high: 30}\n- {key: estimator.ekf.mahalanobis_gate, type: float, low: 4.0, high: 20.0, log: true}\n' >"$tmp/space.yaml"
drive tune "$src/scenarios/mine_dust.yaml" --space "$tmp/space.yaml" --objective ate_rmse_m --trials 2 --seeds 1 \
  --scheduler "$address" --out "$tmp/tune" "${short[@]}" >"$tmp/tune.out" 2>"$tmp/tune.err"
if [ $? -eq 0 ] && grep -q "2 complete" "$tmp/tune.out" && [ -f "$tmp/tune/best.yaml" ]; then
  ok "tune on Dask: $(grep best: "$tmp/tune.out")"
else
  fail "tune on Dask"; cat "$tmp/tune.err" "$tmp/tune.out"
fi

# No scheduler at the address: one line, exit 2, nothing written.
drive sweep "$src/scenarios/mine_dust.yaml" "${grid[@]}" --scheduler tcp://127.0.0.1:9 --out "$tmp/none" \
  >/dev/null 2>"$tmp/none.err"
code=$?
if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/none.err")" -eq 1 ] && grep -q "no Dask scheduler answers" "$tmp/none.err" &&
   [ ! -e "$tmp/none" ]; then
  ok "unreachable scheduler: $(cat "$tmp/none.err")"
else
  fail "unreachable scheduler: exit $code"; cat "$tmp/none.err"
fi
# murk bench sweep starts and stops its own loopback cluster.
MURK_BINARY="$murk" "$py" "$src/tools/bench_sweep.py" --runs 2 --duration 2 --json "$tmp/bench.json" >"$tmp/bench.out" 2>"$tmp/bench.err"
"$py" - "$tmp/bench.json" <<'PY' && ok "bench sweep: $(grep -E 'overhead /|speed-up' "$tmp/bench.out" | tr -s ' ' | tr '\n' ';')" || { fail "bench sweep"; cat "$tmp/bench.err"; }
import json, sys
b = json.load(open(sys.argv[1]))
assert b["runs"] == 2 and len(b["flight_s"]) == len(b["round_trip_s"]) == 2, b
assert all(r > f > 0 for r, f in zip(b["round_trip_s"], b["flight_s"])), b
assert 0 < b["overhead_ratio"] < 1 and b["wall_1_worker_s"] > 0 and b["wall_2_workers_s"] > 0, b
PY
exit $((failures > 0))
