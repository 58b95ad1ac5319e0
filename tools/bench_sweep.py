"""`murk bench sweep`: what the Dask engine of `murk sweep` and `murk tune`
costs, on a loopback cluster this script starts (a scheduler and one or two
workers on 127.0.0.1, one thread each) and stops by PID.

  overhead   K flights on one worker, one at a time: per flight the client's
             round trip (submit to result, files written) minus the flight's
             own time on the worker; reported as a ratio of the two sums
             (the goal: below 2 %)
  speed-up   the same K flights submitted at once to one worker and to two:
             the ratio of the wall times (at most the number of cores)

The flights are mine_dust at half resolution, DURATION simulated seconds.

usage: bench_sweep.py [--runs K] [--duration S] [--json FILE]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import engines


class LoopbackCluster:
    """`dask scheduler` and `dask worker` processes bound to 127.0.0.1."""

    def __init__(self, workers, tmp):
        self.procs = []
        sched_file = os.path.join(tmp, "scheduler-%d.json" % workers)
        self.start(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                    "--dashboard-address", "127.0.0.1:0", "--scheduler-file", sched_file], tmp)
        for _ in range(200):
            if os.path.exists(sched_file) and os.path.getsize(sched_file):
                break
            time.sleep(0.1)
        with open(sched_file) as f:
            self.address = json.load(f)["address"]
        for i in range(workers):
            self.start(["dask", "worker", self.address, "--host", "127.0.0.1", "--dashboard-address",
                        "127.0.0.1:0", "--nthreads", "1", "--no-nanny",
                        "--local-directory", os.path.join(tmp, "w%d-%d" % (workers, i))], tmp)
        from distributed import Client
        with Client(self.address, timeout="10s") as c:
            c.wait_for_workers(workers, timeout=60)

    def start(self, cmd, tmp):
        log = open(os.path.join(tmp, "%s-%d.log" % (cmd[1], len(self.procs))), "w")
        self.procs.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL))

    def stop(self):
        for p in reversed(self.procs):
            p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def flights(k, duration, out):
    half = os.path.join(engines.ROOT, "tests", "data", "half_resolution.yaml")
    return [{"scenario": os.path.join(engines.ROOT, "scenarios", "mine_dust.yaml"), "seed": s, "setting": [],
             "sets": ["output.video=false", "@" + half, "duration_s=%g" % duration],
             "folder": os.path.join(out, "seed-%d" % s)} for s in range(1, k + 1)]


def timed_batch(engine, a, out, what):
    """The wall time of the K flights submitted at once."""
    t0 = time.monotonic()
    engines.fly(engine, flights(a.runs, a.duration, out), "bench sweep, " + what)
    return time.monotonic() - t0


def main(argv):
    ap = argparse.ArgumentParser(prog="murk bench sweep")
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    murk = engines.default_binary()
    if not os.access(murk, os.X_OK):
        sys.stderr.write("murk: %s: no murk binary (run tools/murk bench sweep)\n" % murk)
        return 2
    result = {"runs": a.runs, "duration_s": a.duration, "cores": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="murk-bench-sweep-") as tmp:
        one = LoopbackCluster(1, tmp)
        try:
            engine = engines.DaskEngine(murk, one.address)
            rtt, own = [], []
            for run in flights(a.runs, a.duration, os.path.join(tmp, "sequential")):
                engine.submit(run)
                _, o = engine.next_done()
                if o["code"] != 0:
                    raise SystemExit("murk: bench sweep: a flight failed (exit %d)" % o["code"])
                rtt.append(o["round_trip_s"])
                own.append(o["seconds"])
            result["wall_1_worker_s"] = timed_batch(engine, a, os.path.join(tmp, "one"), "1 worker")
            engine.close()
        finally:
            one.stop()
        two = LoopbackCluster(2, tmp)
        try:
            engine = engines.DaskEngine(murk, two.address)
            result["wall_2_workers_s"] = timed_batch(engine, a, os.path.join(tmp, "two"), "2 workers")
            engine.close()
        finally:
            two.stop()
    overhead = [r - s for r, s in zip(rtt, own)]
    result.update({"flight_s": own, "round_trip_s": rtt, "overhead_s": overhead,
                   "overhead_ratio": sum(overhead) / sum(own),
                   "speedup_2_workers": result["wall_1_worker_s"] / result["wall_2_workers_s"]})
    print("murk bench sweep: %d flights of %g s (mine_dust, half resolution) on a loopback Dask cluster, %d cores"
          % (a.runs, a.duration, result["cores"]))
    print("  flight on the worker      %.3f s mean" % (sum(own) / len(own)))
    print("  client round trip         %.3f s mean" % (sum(rtt) / len(rtt)))
    print("  engine overhead per run   %.1f ms mean (max %.1f ms)" % (1e3 * sum(overhead) / len(overhead),
                                                                     1e3 * max(overhead)))
    print("  overhead / flight time    %.2f %%   (goal < 2 %%)" % (100 * result["overhead_ratio"]))
    print("  %d flights, 1 worker       %.2f s wall" % (a.runs, result["wall_1_worker_s"]))
    print("  %d flights, 2 workers      %.2f s wall" % (a.runs, result["wall_2_workers_s"]))
    print("  speed-up of 2 workers     %.2fx" % result["speedup_2_workers"])
    if a.json:
        engines.write_atomically(a.json, json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
