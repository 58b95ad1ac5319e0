"""`murk sweep`: a scenario flown over a grid of settings × seeds, every
flight one `murk run` (tools/engines.py: local processes or Dask workers).

  OUT/runs/<setting>/seed-<S>/   each run's folder
  OUT/sweep.csv    one row per run: the grid's keys, seed, status, exit code,
                   where it ran and how long it took, and every figure of its
                   metrics.json (nested maps as a.b, lists by their length)
  OUT/sweep.json   per setting: median, quartiles and count over the seeds of
                   drift, ATE, ANEES, final error and CPU share
  OUT/report.html  a sortable table, heat maps for a two-key grid, metrics
                   against each key (tools/sweep_report.py)

A rerun with the same OUT skips the finished runs (their folder exists) and
retries the failed ones (murk exited without a folder); a larger grid reuses
the settings it shares.  Ctrl-C or SIGTERM stops the flights under way and
removes what they had written.

usage: sweep.py SCENARIO --grid KEY=V1,V2,... [--grid ...] --seeds 1-5
                [--jobs N | --scheduler tcp://HOST:PORT [--shared-fs]]
                [--set key=value]... [--set-file FILE]... [--out DIR]
Exit codes: 0 every run ok, 1 a run failed or a flight did not end ok,
2 bad input (before any run), 130 stopped.
"""
import csv
import datetime
import io
import json
import os
import subprocess
import sys

import engines
from engines import BadInput

SUMMARY_METRICS = ("drift_percent", "ate_rmse_m", "nees_position_mean", "final_position_error_m",
                   "estimator_cpu_fraction")


def parse_grid(text):
    """ "KEY=V1,V2" → (KEY, [V1, V2]); a value holds no comma."""
    key, sep, values = text.partition("=")
    if not sep or not key:
        raise BadInput("--grid %s: expected KEY=V1,V2,..." % text)
    vals = values.split(",") if values else []
    if not vals or any(v == "" for v in vals):
        raise BadInput("--grid %s: an empty value (expected KEY=V1,V2,...)" % text)
    if len(set(vals)) != len(vals):
        raise BadInput("--grid %s: a value is listed twice" % text)
    return key, vals


def rows_of(runs, outcomes, out):
    rows = []
    for run in runs:
        row = {k: v for k, v in run["setting"]}
        row["seed"] = run["seed"]
        m = engines.flat_metrics(run["folder"])
        o = outcomes.get(run["folder"])
        if o is None:  # finished before this invocation
            try:
                with open(os.path.join(run["folder"], "engine.json")) as f:
                    o = json.load(f)
            except (OSError, ValueError):
                o = {}
        row["status"] = (m or {}).get("status") or "failed"
        row["exit_code"] = o.get("code", 0 if m else "")
        row["folder"] = os.path.relpath(run["folder"], out)
        row["host"] = o.get("host", "")
        row["run_seconds"] = round(o["seconds"], 3) if "seconds" in o else ""
        for k, v in (m or {}).items():
            if k not in ("scenario", "seed", "status"):
                row[k] = v
        rows.append(row)
    return rows


def write_csv(path, rows, keys):
    fixed = keys + ["seed", "status", "exit_code", "folder", "host", "run_seconds"]
    metrics = []
    for r in rows:
        metrics += [k for k in r if k not in fixed and k not in metrics]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fixed + metrics, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k, "")) for k in fixed + metrics})
    engines.write_atomically(path, buf.getvalue())


def summarize(scenario, axes, seeds, settings, rows):
    out = {"scenario": scenario, "created": datetime.datetime.now().isoformat(timespec="seconds"),
           "grid": {k: v for k, v in axes}, "seeds": seeds, "settings": []}
    for setting in settings:
        mine = [r for r in rows if all(r[k] == v for k, v in setting)]
        s = {"name": engines.setting_folder(setting), "setting": {k: v for k, v in setting},
             "runs": len(mine), "statuses": {}}
        for r in mine:
            s["statuses"][r["status"]] = s["statuses"].get(r["status"], 0) + 1
        for metric in SUMMARY_METRICS:
            s[metric] = engines.median_iqr([r.get(metric) for r in mine])
        out["settings"].append(s)
    return out


def print_table(summary, out):
    print("%s/report.html" % out)
    keys = list(summary["grid"])
    head = "  ".join("%-14s" % k.split(".")[-1] if not k.endswith(".enabled") else "%-14s" % k.split(".")[-2]
                     for k in keys)
    print("  %s  runs  %-22s %-22s %-16s %-20s" % (head, "drift % (IQR)", "ATE m (IQR)", "ANEES", "final error m"))
    for s in summary["settings"]:
        cell = lambda m, d: "-" if s[m]["median"] is None else "%.*f (%.*f-%.*f)" % (
            d, s[m]["median"], d, s[m]["q1"], d, s[m]["q3"])
        ok = s["statuses"].get("ok", 0)
        print("  %s  %d/%d   %-22s %-22s %-16s %-20s" % (
            "  ".join("%-14s" % s["setting"][k] for k in keys), ok, s["runs"], cell("drift_percent", 2),
            cell("ate_rmse_m", 3), cell("nees_position_mean", 2), cell("final_position_error_m", 3)))


def prepare_out(out, scenario, sets, what):
    """The output folder; a rerun must be the same scenario with the same --set."""
    os.makedirs(out, exist_ok=True)
    setup = {"scenario": os.path.abspath(scenario), "set": sets}
    path = os.path.join(out, what + "_setup.json")
    if os.path.exists(path):
        with open(path) as f:
            before = json.load(f)
        if before != setup:
            raise BadInput("--out %s: made by another experiment (%s with %s), not mixed with this one" % (
                out, before["scenario"], " ".join(before["set"])))
    else:
        engines.write_atomically(path, json.dumps(setup, indent=2) + "\n")


def main(argv):
    ap = engines.OneLineParser("murk sweep", "docs/scale.md")
    ap.add_argument("scenario")
    ap.add_argument("--grid", action="append", default=[], required=True)
    ap.add_argument("--seeds", required=True)
    engines.add_run_options(ap)
    ap.add_argument("--no-report", action="store_true")
    a = ap.parse_args(argv)
    engines.install_termination_handler()
    murk = engines.default_binary()
    try:
        sets = engines.check_run_options(a, murk)
        seeds = engines.check(murk, a.scenario, sets, a.seeds)
        axes = [parse_grid(g) for g in a.grid]
        keys = [k for k, _ in axes]
        if len(set(keys)) != len(keys):
            raise BadInput("--grid: a key is given twice")
        for key, values in axes:
            for v in values:
                engines.check(murk, a.scenario, sets + ["%s=%s" % (key, v)])
        name = os.path.splitext(os.path.basename(a.scenario))[0]
        out = a.out or os.path.join("runs", "sweep-%s-%s" % (name, datetime.datetime.now().strftime("%Y%m%d-%H%M%S")))
        engine = engines.make_engine(murk, a.jobs, a.scheduler, a.shared_fs)
        prepare_out(out, a.scenario, sets, "sweep")
    except BadInput as e:
        sys.stderr.write("murk: %s\n" % e)
        return 2
    settings = engines.cross_product(axes)
    runs = [{"scenario": os.path.abspath(a.scenario), "seed": seed, "sets": sets + ["%s=%s" % kv for kv in s],
             "setting": s, "folder": os.path.join(os.path.abspath(out), "runs", engines.setting_folder(s),
                                                  "seed-%d" % seed)}
            for s in settings for seed in seeds]
    sys.stderr.write("sweep: %d settings x %d seeds on %s\n" % (len(settings), len(seeds), engine.describe()))
    try:
        outcomes = engines.fly(engine, runs, "sweep")
    except KeyboardInterrupt:
        return 130
    finally:
        engine.close()
    rows = rows_of(runs, outcomes, out)
    write_csv(os.path.join(out, "sweep.csv"), rows, keys)
    summary = summarize(name, axes, seeds, settings, rows)
    engines.write_atomically(os.path.join(out, "sweep.json"), json.dumps(summary, indent=2) + "\n")
    if not a.no_report:
        report = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sweep_report.py")
        if subprocess.run([sys.executable, report, out]).returncode != 0:
            sys.stderr.write("murk: warning: no sweep report (%s failed)\n" % report)
    print_table(summary, out)
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
