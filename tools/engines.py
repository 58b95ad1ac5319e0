"""Where the flights of `murk trials`, `murk sweep` and `murk tune` run: a
pool of local murk processes, or the workers of a Dask cluster.  Every
flight is one `murk run` of the C++ binary; these engines only start it and
bring its results back.

A run is a dict: {"scenario", "seed", "sets": ["key=value", ...],
"folder": its final run folder on this machine}.  Its outcome is a dict:
{"code": murk's exit code, "seconds": the flight's wall time where it ran,
"host": where it ran}.  A run is finished when its folder exists: `murk run`
writes under FOLDER.partial-<pid> and renames it into place when it ends, and
the Dask client writes a fetched run the same way, so a folder is whole or
absent.  A stopped run leaves at most a .partial-* folder and its FOLDER.log,
which remove_stale_partials() deletes before a rerun.

  engine = LocalEngine(murk, jobs) | DaskEngine(murk, "tcp://host:8786")
  engine.submit(run); run, outcome = engine.next_done(); engine.stop()
"""
import argparse
import glob
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FETCH_LIMIT_BYTES = 1 << 20  # files a Dask worker sends back: metrics, config, plots, report


class BadInput(Exception):
    """Bad input to a driver: reported as one line and exit code 2."""


class OneLineParser(argparse.ArgumentParser):
    """Bad options: one line on stderr and exit 2, as murk's own errors."""

    def __init__(self, prog, doc):
        super().__init__(prog=prog)
        self.doc = doc

    def error(self, message):
        sys.stderr.write("murk: %s: %s (see %s)\n" % (self.prog.split()[-1], message, self.doc))
        sys.exit(2)


def add_run_options(ap):
    """The options of sweep and tune that say how and where flights run."""
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler")
    ap.add_argument("--shared-fs", action="store_true")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--set-file", action="append", default=[], dest="set_files")
    ap.add_argument("--out")


def check_run_options(a, murk):
    """The checks every driver makes first; returns the --set list of every
    flight: no video, the --set-files (absolute), the --sets."""
    if not os.access(murk, os.X_OK):
        raise BadInput("%s: no murk binary (build it, or run tools/murk)" % murk)
    if not os.path.isfile(a.scenario):
        raise BadInput("%s: no such scenario file" % a.scenario)
    if not 1 <= a.jobs <= 256:
        raise BadInput("--jobs %d: expected a whole number from 1 to 256" % a.jobs)
    return ["output.video=false"] + ["@" + os.path.abspath(f) for f in getattr(a, "set_files", [])] + a.overrides


def median_iqr(values):
    """The median and quartiles (numpy's linear interpolation) of the
    numbers among `values`, and how many there are."""
    import numpy as np
    v = [x for x in values if isinstance(x, (int, float)) and not isinstance(x, bool)]
    if not v:
        return {"median": None, "q1": None, "q3": None, "n": 0}
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "n": len(v)}


def default_binary():
    return os.path.abspath(os.environ.get("MURK_BINARY") or os.path.join(ROOT, "build", "release", "bin", "murk"))


def murk_command(murk, run, threads, out):
    return [murk, "run", run["scenario"], "--seed", str(run["seed"]), "--out", out,
            "--threads", str(threads)] + set_args(run["sets"])


def set_args(sets):
    """["key=value", "@FILE", ...] as murk's --set and --set-file options."""
    args = []
    for s in sets:
        args += ["--set-file", s[1:]] if s.startswith("@") else ["--set", s]
    return args


def check(murk, scenario, sets, seeds=None):
    """`murk run --check` of the scenario with `sets` (as murk_command passes
    them), before anything runs: BadInput with murk's own line when murk
    refuses.  With `seeds` ("1-10"), returns the seeds as murk reads them."""
    cmd = [murk, "run", scenario, "--check"] + set_args(sets)
    if seeds is not None:
        cmd += ["--seeds", seeds]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise BadInput((p.stderr.strip().splitlines() or ["murk run --check failed"])[0].replace("murk: ", ""))
    for line in p.stdout.splitlines():
        if line.startswith("seeds:"):
            return [int(x) for x in line.split()[1:]]
    return None


def remove_stale_partials(folder):
    """The leftovers of a run that was stopped: FOLDER.partial-* (murk's) and
    FOLDER.log, which goes into FOLDER as murk.log when the run had finished
    (its driver was stopped between the run's end and filing its log)."""
    for stale in glob.glob(folder + ".partial-*"):
        shutil.rmtree(stale, ignore_errors=True)
    log = folder + ".log"
    if os.path.exists(log):
        if os.path.isdir(folder) and not os.path.exists(os.path.join(folder, "murk.log")):
            os.replace(log, os.path.join(folder, "murk.log"))
        else:
            os.remove(log)


def _die_with_parent():
    """In the child before exec: SIGTERM when the driver dies, even by
    SIGKILL, so that no flight outlives its sweep (Linux prctl)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


class LocalEngine:
    """At most `jobs` murk processes on this machine, each with `threads`
    threads (default: the cores shared among the jobs)."""

    def __init__(self, murk, jobs, threads=None):
        self.murk, self.capacity = murk, jobs
        self.threads = threads or max(1, (os.cpu_count() or 1) // jobs)
        self.running = []  # (process, run, start time, log file)

    def describe(self):
        return "%d local process%s" % (self.capacity, "" if self.capacity == 1 else "es")

    def in_flight(self):
        return len(self.running)

    def submit(self, run):
        remove_stale_partials(run["folder"])
        os.makedirs(os.path.dirname(run["folder"]), exist_ok=True)
        log = open(run["folder"] + ".log", "w")
        p = subprocess.Popen(murk_command(self.murk, run, self.threads, run["folder"]),
                             stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             preexec_fn=_die_with_parent)
        self.running.append((p, run, time.monotonic(), log))

    def next_done(self):
        while True:
            for item in self.running:
                p, run, t0, log = item
                code = p.poll()
                if code is None:
                    continue
                log.close()
                self.running.remove(item)
                if os.path.isdir(run["folder"]):
                    os.replace(log.name, os.path.join(run["folder"], "murk.log"))
                return run, {"code": code, "seconds": time.monotonic() - t0, "host": socket.gethostname(),
                             "log": log.name}
            time.sleep(0.2)

    def stop(self):
        """Stops the running flights; what they had written is removed."""
        for p, _, _, _ in self.running:
            p.send_signal(signal.SIGTERM)
        for p, run, _, log in self.running:
            p.wait()
            log.close()
            remove_stale_partials(run["folder"])  # the log too
        self.running = []

    def close(self):
        pass


def run_on_worker(murk, root, run, threads, shared_fs, fetch_limit):
    """On a Dask worker: one `murk run`.  Paths under the client's tree
    `root` are taken under the worker's $MURK_ROOT when it is set (a worker
    with the tree elsewhere).  With a shared file system the run folder is
    written in place; otherwise in a temporary folder whose files up to
    `fetch_limit` bytes come back to the client (as {relative path: bytes})
    and whose larger files are listed (name → size) and deleted."""
    import os, shutil, socket, subprocess, tempfile, time
    try:
        from distributed import get_worker
        where = get_worker().address
    except (ImportError, ValueError):
        where = socket.gethostname()
    here = os.environ.get("MURK_ROOT")
    local = (lambda p: os.path.join(here, os.path.relpath(p, root)) if here and p.startswith(root + os.sep) else p)
    murk = os.environ.get("MURK_BINARY") or local(murk)
    run = dict(run, scenario=local(run["scenario"]),
               sets=[("@" + local(s[1:])) if s.startswith("@") else s for s in run["sets"]])
    t0 = time.monotonic()
    tmp = None if shared_fs else tempfile.mkdtemp(prefix="murk-run-")
    out = run["folder"] if shared_fs else os.path.join(tmp, "run")
    if shared_fs:
        os.makedirs(os.path.dirname(out), exist_ok=True)
    try:
        p = subprocess.run(murk_command(murk, run, threads, out), capture_output=True, text=True,
                           stdin=subprocess.DEVNULL)
        result = {"code": p.returncode, "seconds": time.monotonic() - t0, "host": where,
                  "log_text": p.stdout + p.stderr, "files": None, "left": {}}
        if not shared_fs and os.path.isdir(out):
            result["files"] = {}
            for base, _, names in os.walk(out):
                for name in names:
                    path = os.path.join(base, name)
                    rel, size = os.path.relpath(path, out), os.path.getsize(path)
                    if size <= fetch_limit:
                        with open(path, "rb") as f:
                            result["files"][rel] = f.read()
                    else:
                        result["left"][rel] = size
        return result
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


class DaskEngine:
    """The workers of a Dask scheduler (distributed, Debian's
    python3-distributed).  Each run is one task; a worker runs one flight
    per thread it has (`dask worker --nthreads 1` for one at a time)."""

    def __init__(self, murk, address, threads=1, shared_fs=False, fetch_limit=FETCH_LIMIT_BYTES):
        import logging
        import cloudpickle
        import distributed
        # The workers need not import this module: its functions travel by value.
        cloudpickle.register_pickle_by_value(sys.modules[__name__])
        logging.getLogger("distributed").setLevel(logging.ERROR)
        self.distributed = distributed
        try:
            self.client = distributed.Client(address, timeout="5s")
        except (OSError, TimeoutError, ValueError) as e:
            raise BadInput("--scheduler %s: no Dask scheduler answers (%s)" % (address, str(e).splitlines()[0]))
        workers = self.client.scheduler_info()["workers"]
        if not workers:
            self.client.close()
            raise BadInput("--scheduler %s: the scheduler has no workers" % address)
        self.capacity = sum(w["nthreads"] for w in workers.values())
        self.address, self.murk, self.threads = address, murk, threads
        self.shared_fs, self.fetch_limit = shared_fs, fetch_limit
        self.pending = distributed.as_completed()
        self.runs = {}  # future key → (run, submit time)
        self.overheads = []  # per run: client round trip − the worker's flight time, s

    def describe(self):
        return "Dask at %s (%d worker threads)" % (self.address, self.capacity)

    def in_flight(self):
        return len(self.runs)

    def submit(self, run):
        remove_stale_partials(run["folder"])
        f = self.client.submit(run_on_worker, self.murk, ROOT, run, self.threads, self.shared_fs,
                               self.fetch_limit, pure=False)
        self.runs[f.key] = (run, time.monotonic(), f)
        self.pending.add(f)

    def next_done(self):
        f = next(self.pending)
        run, t0, _ = self.runs.pop(f.key)
        try:
            r = f.result()
        except Exception as e:  # the worker died or the task raised: the run has no folder
            return run, {"code": -1, "seconds": 0.0, "host": "?", "log": None, "error": str(e)}
        rtt = time.monotonic() - t0
        self.overheads.append(rtt - r["seconds"])
        folder = run["folder"]
        if r["files"] is not None:
            partial = folder + ".partial-%d" % os.getpid()
            shutil.rmtree(partial, ignore_errors=True)
            for rel, data in r["files"].items():
                path = os.path.join(partial, rel)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "wb") as fh:
                    fh.write(data)
            with open(os.path.join(partial, "murk.log"), "w") as fh:
                fh.write(r["log_text"])
            if r["left"]:
                with open(os.path.join(partial, "left_on_worker.txt"), "w") as fh:
                    fh.write("# files larger than %d bytes, not fetched from %s (deleted there)\n"
                             % (self.fetch_limit, r["host"]))
                    for rel, size in sorted(r["left"].items()):
                        fh.write("%s %d\n" % (rel, size))
            os.makedirs(os.path.dirname(folder), exist_ok=True)
            os.replace(partial, folder)
        elif os.path.isdir(folder):  # written in place on a shared file system
            with open(os.path.join(folder, "murk.log"), "w") as fh:
                fh.write(r["log_text"])
        log = None
        if not os.path.isdir(folder):
            log = folder + ".log"
            with open(log, "w") as fh:
                fh.write(r["log_text"])
        return run, {"code": r["code"], "seconds": r["seconds"], "host": r["host"], "log": log,
                     "round_trip_s": rtt}

    def stop(self):
        """Cancels the runs not yet back; what a worker sends later is dropped
        (on a shared file system a flight already started still ends in place)."""
        self.client.cancel([f for _, _, f in self.runs.values()])
        self.runs = {}

    def close(self):
        self.client.close()


def fly(engine, runs, what):
    """Flies the runs that have no folder yet, at most engine.capacity at a
    time; returns {folder: outcome}, and writes each outcome (exit code,
    seconds, host) to FOLDER/engine.json.  Ctrl-C or SIGTERM: the flights
    under way are stopped and KeyboardInterrupt goes on up."""
    todo = [r for r in runs if not os.path.isdir(r["folder"])]
    for r in runs:  # a finished run whose driver was stopped before it filed the run's log
        if os.path.isdir(r["folder"]):
            remove_stale_partials(r["folder"])
    progress = Progress(what, len(runs), len(runs) - len(todo))
    progress.show(0)
    outcomes, failed = {}, []
    try:
        queue = list(todo)
        while queue or engine.in_flight():
            while queue and engine.in_flight() < engine.capacity:
                engine.submit(queue.pop(0))
            run, outcome = engine.next_done()
            outcomes[run["folder"]] = outcome
            if os.path.isdir(run["folder"]):
                write_atomically(os.path.join(run["folder"], "engine.json"), json.dumps(
                    {k: outcome[k] for k in ("code", "seconds", "host")}) + "\n")
            else:
                failed.append((run, outcome))
            progress.done += 1
            while queue and engine.in_flight() < engine.capacity:
                engine.submit(queue.pop(0))
            progress.show(engine.in_flight())
    except KeyboardInterrupt:
        engine.stop()
        progress.end()
        sys.stderr.write("%s: stopped; the finished runs are kept, a rerun goes on from them\n" % what)
        raise
    progress.end()
    for run, o in failed:
        sys.stderr.write("%s: %s seed %d: murk exited %d without a run folder (see %s)\n" % (
            what, setting_folder(run["setting"]), run["seed"], o["code"], o.get("log") or o.get("error")))
    return outcomes


def make_engine(murk, jobs, scheduler, shared_fs=False, fetch_limit=FETCH_LIMIT_BYTES):
    if scheduler:
        return DaskEngine(murk, scheduler, shared_fs=shared_fs, fetch_limit=fetch_limit)
    return LocalEngine(murk, jobs)


def install_termination_handler():
    """SIGTERM (kill, a batch system's time limit) stops a driver as Ctrl-C does."""
    def raise_interrupt(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, raise_interrupt)


def cross_product(axes):
    """[(key, [values])] → every setting, a list of [(key, value)], the last
    key varying fastest."""
    settings = [[]]
    for key, values in axes:
        settings = [s + [(key, v)] for s in settings for v in values]
    return settings


def setting_folder(setting):
    """A setting's folder name: key=value joined by +, safe for a file system."""
    import re
    name = "+".join("%s=%s" % kv for kv in setting) or "scenario"
    return re.sub(r"[^A-Za-z0-9._=+-]", "_", name)


class Progress:
    """`<what>: D of N runs done, R running   ETA h:mm:ss` on stderr, on one
    line on a terminal; the ETA from this invocation's pace."""

    def __init__(self, what, total, done, unit="runs"):
        self.what, self.total, self.done, self.unit = what, total, done, unit
        self.first, self.t0 = done, time.monotonic()
        self.tty = sys.stderr.isatty()

    def show(self, running):
        eta = ""
        if self.done > self.first:
            s = int((time.monotonic() - self.t0) / (self.done - self.first) * (self.total - self.done))
            eta = "   ETA %d:%02d:%02d" % (s // 3600, s // 60 % 60, s % 60)
        line = "%s: %d of %d %s done, %d running%s" % (self.what, self.done, self.total, self.unit, running, eta)
        sys.stderr.write(("\r" + line + "\033[K") if self.tty else line + "\n")
        sys.stderr.flush()

    def finished(self, running):
        self.done += 1
        self.show(running)

    def end(self):
        if self.tty:
            sys.stderr.write("\n")


def write_atomically(path, text):
    partial = path + ".partial-%d" % os.getpid()
    with open(partial, "w") as f:
        f.write(text)
    os.replace(partial, path)


# metrics.json's figures that measure the machine rather than the flight:
# they differ between two runs of one flight.
TIMING_METRICS = ("wall_time_s", "real_time_factor", "mpc_ms_p99", "mpc_cpu_fraction", "estimator_cpu_fraction",
                  "estimator_cpu_s", "estimator_ms_p99", "estimator_ms_per_frame_mean", "plan_time_s",
                  "plan_first_solution_s", "threads", "run_seconds", "host")


def is_timing(name):
    return name in TIMING_METRICS or name.startswith("cpu_s_per_sim_s.")


def flat_metrics(folder):
    """metrics.json of a run folder as one flat {name: scalar}: nested maps
    as a.b, lists by their length; None when there is no metrics.json."""
    import json
    try:
        with open(os.path.join(folder, "metrics.json")) as f:
            m = json.load(f)
    except (OSError, ValueError):
        return None
    flat = {}
    for k, v in m.items():
        if isinstance(v, dict):
            for k2, v2 in v.items():
                flat["%s.%s" % (k, k2)] = v2
        elif isinstance(v, list):
            flat[k] = len(v)
        else:
            flat[k] = v
    return flat
