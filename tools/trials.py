"""`murk trials`: the paper's experiment (Khattak et al. 2019, Section IV) as
one command.  Each arm is a setting of the compared keys; each arm flies the
scenario once per seed, closed loop, in parallel processes of the murk
binary (every flight is computed in C++).  Then it writes

  OUT/<arm>/seed-<S>/   each run's bundle (`murk run`)
  OUT/trials.json       per run its figures, per arm their medians, and the
                        tests between the arms (below)
  OUT/report.html       boxplots, D-optimality bands, final errors, track
                        lengths, frames with the mask (tools/trials_report.py)

Statistics (scipy.stats, Debian's python3-scipy), with the runs of an arm as
its sample: one-way ANOVA (F, df, p) and Kruskal-Wallis (H, p, tie
corrected) of features inserted, of the median track length and of the
final D-optimality between the arms.

A rerun with the same OUT skips the runs that finished (their folder exists:
`murk run` renames it into place when it ends) and recomputes trials.json.

usage: trials.py SCENARIO --seeds 1-10 [--compare KEY=A,B]... [--set key=value]...
                 [--jobs N] [--out DIR]
The murk binary: $MURK_BINARY, else build/release/bin/murk of this tree
(`tools/murk trials` builds it and sets it).
Exit codes: 0 all runs ok, 1 a run failed, 2 bad input.
"""
import csv
import datetime
import json
import math
import os
import subprocess
import sys

import numpy as np
from scipy import stats

import engines
from engines import BadInput

DEFAULT_COMPARE = "estimator.entropy_mask.enabled=true,false"
DOPT_GRID_S = 0.5          # the D-optimality series' sampling
TRACK_BINS = [0, 1, 2, 3, 5, 9, 17, 33, 65, 129, 257]  # frames; the last bin is open


def parse_compare(text):
    """ "KEY=A,B" → (KEY, [A, B]); a value may hold no comma."""
    key, sep, values = text.partition("=")
    if not sep or not key or not values:
        raise BadInput("--compare %s: expected KEY=A,B" % text)
    vals = values.split(",")
    if len(vals) < 2 or any(v == "" for v in vals) or len(set(vals)) != len(vals):
        raise BadInput("--compare %s: expected two or more distinct values" % text)
    return key, vals


def run_all(murk, scenario, out, arms, seeds, overrides, jobs):
    runs = [{"scenario": scenario, "seed": seed, "setting": setting,
             "sets": ["output.video=false"] + overrides + ["%s=%s" % kv for kv in setting],
             "folder": os.path.join(out, engines.setting_folder(setting), "seed-%d" % seed)}
            for setting in arms for seed in seeds]
    todo = [r for r in runs if not os.path.isdir(r["folder"])]
    threads = max(1, (os.cpu_count() or 1) // max(1, min(jobs, len(todo))))
    engines.fly(engines.LocalEngine(murk, jobs, threads), runs, "trials")
    return runs


def dopt_series(folder):
    """The D-optimality det(Σ_pose)^(1/6) of estimator.csv on a DOPT_GRID_S
    grid of simulated time (the latest frame's value at each grid time)."""
    t, d = [], []
    with open(os.path.join(folder, "estimator.csv")) as f:
        reader = csv.reader(f)
        header = next(reader)
        ti, di = 0, header.index("d_optimality")
        for row in reader:
            t.append(int(row[ti]) * 1e-9)
            d.append(float(row[di]))
    if not t:
        return {"t_s": [], "dopt": []}
    grid = np.arange(math.ceil(t[0] / DOPT_GRID_S) * DOPT_GRID_S, t[-1] + 1e-9, DOPT_GRID_S)
    idx = np.searchsorted(t, grid, side="right") - 1
    return {"t_s": [round(float(g), 3) for g in grid], "dopt": [d[i] for i in idx]}


def track_lengths(folder):
    frames = {"visible": [], "thermal": []}
    with open(os.path.join(folder, "tracks.csv")) as f:
        for row in csv.DictReader(f):
            frames[row["camera"]].append(int(row["frames"]))
    every = frames["visible"] + frames["thermal"]
    counts = np.histogram(every, bins=TRACK_BINS + [max(every + [TRACK_BINS[-1]]) + 1])[0] if every else []
    return {"median": float(np.median(every)) if every else None,
            "mean": float(np.mean(every)) if every else None,
            "never_measured_fraction": float(np.mean(np.array(every) == 0)) if every else None,
            "count": len(every),
            "per_camera_median": {c: (float(np.median(v)) if v else None) for c, v in frames.items()},
            "histogram": {"edges": TRACK_BINS, "counts": [int(c) for c in counts]}}


def run_record(run):
    folder = run["folder"]
    rec = {"seed": run["seed"], "folder": os.path.relpath(folder, os.path.dirname(os.path.dirname(folder)))}
    try:
        with open(os.path.join(folder, "metrics.json")) as f:
            m = json.load(f)
    except (OSError, ValueError):
        rec["status"] = "no_run"
        return rec
    e = m if "features_inserted" in m else {}
    rec.update({
        "status": m.get("status"),
        "features_inserted": e.get("features_inserted"),
        "features_inserted_visible": e.get("features_inserted_visible"),
        "features_inserted_thermal": e.get("features_inserted_thermal"),
        "final_position_error_m": e.get("final_position_error_m"),
        "distance_m": e.get("distance_m"),
        "drift_percent": e.get("drift_percent"),
        "ate_rmse_m": e.get("ate_rmse_m"),
        "nees_position_mean": e.get("nees_position_mean"),
        "dopt_final": e.get("dopt_final"),
        "diverged": e.get("diverged"),
        "resets": e.get("resets"),
        "safety_events": m.get("safety_events", []),
    })
    if e:
        rec["track_length"] = track_lengths(folder)
        rec["dopt"] = dopt_series(folder)
    return rec


def tests_between(groups):
    """One-way ANOVA and Kruskal-Wallis between the arms' samples (None
    when fewer than two arms have two values, or every value is equal)."""
    groups = [[x for x in g if x is not None] for g in groups]
    if len([g for g in groups if len(g) >= 2]) < 2 or len(groups) < 2 or any(len(g) == 0 for g in groups):
        return None, None
    n = sum(len(g) for g in groups)
    if len(set(x for g in groups for x in g)) < 2:
        return None, None
    F, p = stats.f_oneway(*groups)
    H, pk = stats.kruskal(*groups)
    finite = lambda x: float(x) if math.isfinite(x) else None  # F = inf when every arm is constant: JSON has no inf
    anova = {"F": finite(F), "p": finite(p), "df_between": len(groups) - 1, "df_within": n - len(groups)}
    return anova, {"H": finite(H), "p": finite(pk), "df": len(groups) - 1}


def summarize(scenario, compares, seeds, runs):
    arms = []
    for setting in engines.cross_product(compares):
        recs = [run_record(r) for r in runs if r["setting"] == setting]
        arm = {"name": engines.setting_folder(setting), "setting": {k: v for k, v in setting}, "runs": recs}
        flew = [r for r in recs if r.get("features_inserted") is not None]
        arm["median_features_inserted"] = engines.median_iqr([r["features_inserted"] for r in flew])["median"]
        arm["features_inserted"] = engines.median_iqr([r["features_inserted"] for r in flew])
        arm["track_length"] = engines.median_iqr([r["track_length"]["median"] for r in flew])
        arm["dopt_final"] = engines.median_iqr([r["dopt_final"] for r in flew])
        arm["final_position_error_m"] = engines.median_iqr([r["final_position_error_m"] for r in flew])
        arm["drift_percent"] = engines.median_iqr([r["drift_percent"] for r in flew])
        arm["ate_rmse_m"] = engines.median_iqr([r["ate_rmse_m"] for r in flew])
        arm["statuses"] = {s: sum(1 for r in recs if r["status"] == s) for s in sorted(set(r["status"] for r in recs))}
        arms.append(arm)
    out = {"scenario": scenario, "created": datetime.datetime.now().isoformat(timespec="seconds"),
           "seeds": seeds, "compare": {k: v for k, v in compares}, "arms": arms,
           "anova": {}, "kruskal": {}}

    def flown(arm, pick):
        return [pick(r) for r in arm["runs"] if r.get("features_inserted") is not None]

    picks = [("features_inserted", lambda r: r["features_inserted"]),
             ("track_length", lambda r: r["track_length"]["median"]),
             ("dopt_final", lambda r: r["dopt_final"])]
    for name, pick in picks:
        anova, kruskal = tests_between([flown(a, pick) for a in arms])
        out["anova"][name] = anova
        out["kruskal"][name] = kruskal
    # With two or more compared keys: the last key's arms tested against each
    # other at each setting of the others (the mask's effect at each dust level).
    if len(compares) > 1:
        last = compares[-1][0]
        out["within"] = []
        fixed_settings = []
        for a in arms:
            fixed = {k: v for k, v in a["setting"].items() if k != last}
            if fixed not in fixed_settings:
                fixed_settings.append(fixed)
        for fixed in fixed_settings:
            group = [a for a in arms if all(a["setting"][k] == v for k, v in fixed.items())]
            block = {"fixed": fixed, "compared": last, "anova": {}, "kruskal": {}}
            for name, pick in picks:
                block["anova"][name], block["kruskal"][name] = tests_between([flown(a, pick) for a in group])
            out["within"].append(block)
    return out


def write_json(path, data):
    partial = path + ".partial-%d" % os.getpid()
    with open(partial, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")
    os.replace(partial, path)


def print_summary(t, out):
    print("%s/report.html" % out)
    print("  arm%s  runs  features inserted (median, IQR)   track length   final error m   drift %%"
          % (" " * 40))
    for a in t["arms"]:
        fi, tl, fe, dr = a["features_inserted"], a["track_length"], a["final_position_error_m"], a["drift_percent"]
        fmt = lambda s, d=0: "-" if s["median"] is None else ("%.*f (%.*f-%.*f)" % (d, s["median"], d, s["q1"], d, s["q3"]))
        print("  %-43s %4d  %-32s %-14s %-15s %s" % (a["name"], len(a["runs"]), fmt(fi), fmt(tl, 1),
                                                       fmt(fe, 3), fmt(dr, 2)))
    for name in ("features_inserted", "track_length", "dopt_final"):
        an, kw = t["anova"][name], t["kruskal"][name]
        if an and an["F"] is not None:
            print("  %-18s ANOVA F(%d, %d) = %.3f, p = %.3g;  Kruskal-Wallis H = %.3f, p = %.3g"
                  % (name, an["df_between"], an["df_within"], an["F"], an["p"], kw["H"], kw["p"]))
    for block in t.get("within", []):
        an, kw = block["anova"]["features_inserted"], block["kruskal"]["features_inserted"]
        if an and an["F"] is not None:
            print("  %s at %s: features inserted F = %.3f, p = %.3g; H = %.3f, p = %.3g"
                  % (block["compared"], ", ".join("%s=%s" % kv for kv in block["fixed"].items()),
                     an["F"], an["p"], kw["H"], kw["p"]))


def main(argv):
    ap = engines.OneLineParser("murk trials", "murk trials --help")
    ap.add_argument("scenario")
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--compare", action="append", default=[])
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--jobs", type=int, default=min(64, os.cpu_count() or 1))
    ap.add_argument("--out")
    ap.add_argument("--no-report", action="store_true")
    a = ap.parse_args(argv)
    a.murk = engines.default_binary()
    engines.install_termination_handler()
    try:
        a.set_files = []
        engines.check_run_options(a, a.murk)
        seeds = engines.check(a.murk, a.scenario, a.overrides, a.seeds)
        compares = [parse_compare(c) for c in (a.compare or [DEFAULT_COMPARE])]
        keys = [k for k, _ in compares]
        if len(set(keys)) != len(keys):
            raise BadInput("--compare: a key is compared twice")
        arms = engines.cross_product(compares)
        for setting in arms:
            engines.check(a.murk, a.scenario, a.overrides + ["%s=%s" % kv for kv in setting])
    except BadInput as e:
        sys.stderr.write("murk: %s\n" % e)
        return 2
    name = os.path.splitext(os.path.basename(a.scenario))[0]
    out = a.out or os.path.join("runs", "trials-%s-%s" % (name, datetime.datetime.now().strftime("%Y%m%d-%H%M%S")))
    os.makedirs(out, exist_ok=True)
    setup = {"scenario": os.path.abspath(a.scenario), "set": a.overrides}
    setup_file = os.path.join(out, "trials_setup.json")
    if os.path.exists(setup_file):  # a rerun: the finished runs must be the same experiment
        with open(setup_file) as f:
            before = json.load(f)
        if before != setup:
            sys.stderr.write("murk: --out %s: made by another experiment (%s with --set %s), not mixed with this one\n"
                             % (out, before["scenario"], " ".join(before["set"]) or "none"))
            return 2
    else:
        write_json(setup_file, setup)
    try:
        runs = run_all(a.murk, a.scenario, out, arms, seeds, a.overrides, a.jobs)
    except KeyboardInterrupt:
        return 130
    t = summarize(name, compares, seeds, runs)
    write_json(os.path.join(out, "trials.json"), t)
    if not a.no_report:
        report = os.path.join(os.path.dirname(os.path.abspath(__file__)), "trials_report.py")
        if subprocess.run([sys.executable, report, out]).returncode != 0:
            sys.stderr.write("murk: warning: no trials report (%s failed)\n" % report)
    print_summary(t, out)
    return 0 if all(r.get("status") == "ok" for a_ in t["arms"] for r in a_["runs"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
