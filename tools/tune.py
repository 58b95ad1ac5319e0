"""`murk tune`: a search of a scenario's parameters for the setting that
minimises a flight metric over seeds, with Optuna (Debian's python3-optuna):
a TPE sampler, and a median pruner that stops a setting whose first seeds are
already worse than the median of the settings before it.  Every flight is one
`murk run` on the engines of tools/engines.py (local processes or Dask).

A trial is one setting of the space, flown on the seeds in order; after seed
k its intermediate value is the objective over its first k seeds, and its
value the objective over all of them:

  objective = median_s m_s   (METRIC:median, the default)
            | P90_s m_s      (METRIC:p90, numpy's linear interpolation)

where m_s is METRIC of the flight with seed s.  A flight that does not end
with status ok fails its trial (the failure is kept in the study; TPE learns
from it nothing but that the setting was tried).

Space file: a YAML list of
  {key: a.b.c, type: float|int, low: L, high: H, log: true|false}
  {key: a.b.c, type: choice, choices: [A, B, ...]}
every key and bound checked with `murk run --check` before any run.

  OUT/study.db            the Optuna storage (SQLite) unless --storage: a
                          rerun with the same OUT resumes the study, going on
                          with an interrupted trial and reusing its flights
  OUT/runs/<p-hash>/      each setting's flights (seed-<S>/) and setting.yaml
  OUT/best.yaml           the best setting as an overlay for
                          `murk run --set-file OUT/best.yaml`
  OUT/study.json          best_value, best_params, and every trial
  OUT/history.png, importance.png, report.html   Optuna's plots and a table

usage: tune.py SCENARIO --space FILE --objective METRIC[:median|p90] --trials N
               --seeds 1-5 [--storage URL] [--jobs N | --scheduler tcp://HOST:PORT]
               [--set key=value]... [--set-file FILE]... [--out DIR]
--trials N: the study's trials in all, counting those of earlier runs.
Exit codes: 0 done, 2 bad input (before any run), 130 stopped.
"""
import datetime
import hashlib
import html
import json
import os
import sys
import warnings

import numpy as np
import yaml

import engines
from engines import BadInput

# Metrics a study may minimise: figures of metrics.json where lower is better
# (tests/apps/tune_test.sh checks that a flight writes each of them).
OBJECTIVES = ("drift_percent", "ate_rmse_m", "final_position_error_m", "nees_position_mean", "tracking_rmse_m",
              "max_excursion_m", "estimator_cpu_fraction", "estimator_ms_p99", "landmark_pixel_error_p50_visible",
              "landmark_pixel_error_p50_thermal", "landmark_inverse_depth_error_p50")
AGGREGATES = {"median": lambda v: float(np.median(v)), "p90": lambda v: float(np.percentile(v, 90))}
SPACE_FIELDS = {"float": {"key", "type", "low", "high", "log"}, "int": {"key", "type", "low", "high", "log"},
                "choice": {"key", "type", "choices"}}


def parse_objective(text):
    metric, _, agg = text.partition(":")
    agg = agg or "median"
    if metric not in OBJECTIVES:
        raise BadInput("--objective %s: unknown metric (choose one of: %s)" % (text, ", ".join(OBJECTIVES)))
    if agg not in AGGREGATES:
        raise BadInput("--objective %s: unknown aggregate '%s' (choose median or p90)" % (text, agg))
    return metric, agg


def yaml_scalar(v):
    """A value as murk's --set reads it (YAML): true/false, repr of floats."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v) if isinstance(v, float) else str(v)


def load_space(path):
    """The space file → [{key, type, low, high, log} | {key, type, choices}],
    with one-line errors naming FILE:LINE."""
    if not os.path.isfile(path):
        raise BadInput("--space %s: no such file" % path)
    try:
        with open(path) as f:
            node = yaml.compose(f)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise BadInput("%s:%d: YAML syntax error: %s" % (path, (mark.line + 1) if mark else 1, getattr(e, "problem", e)))
    if node is None or not isinstance(node, yaml.SequenceNode) or not node.value:
        raise BadInput("%s:1: expected a list of parameters ({key, type, ...})" % path)
    space, keys = [], set()
    for item in node.value:
        where = "%s:%d" % (path, item.start_mark.line + 1)
        if not isinstance(item, yaml.MappingNode):
            raise BadInput("%s: expected a map {key, type, ...}" % where)
        p = yaml.safe_load(yaml.serialize(item))
        lines = {k.value: k.start_mark.line + 1 for k, _ in item.value}
        at = lambda field: "%s:%d: %s" % (path, lines.get(field, item.start_mark.line + 1), field)
        for field in ("key", "type"):
            if field not in p:
                raise BadInput("%s: %s: missing" % (where, field))
        if not isinstance(p["key"], str) or not p["key"]:
            raise BadInput("%s: expected a dotted key" % at("key"))
        if p["key"] in keys:
            raise BadInput("%s: %s is in the space twice" % (at("key"), p["key"]))
        keys.add(p["key"])
        if p["type"] not in SPACE_FIELDS:
            raise BadInput("%s: invalid choice '%s' (choose one of: float, int, choice)" % (at("type"), p["type"]))
        for field in p:
            if field not in SPACE_FIELDS[p["type"]]:
                raise BadInput("%s: unknown field for a %s parameter (known: %s)" % (
                    at(field), p["type"], ", ".join(sorted(SPACE_FIELDS[p["type"]]))))
        if p["type"] == "choice":
            c = p.get("choices")
            if not isinstance(c, list) or not c:
                raise BadInput("%s: expected a non-empty list" % at("choices"))
            if any(isinstance(x, (list, dict)) or x is None for x in c) or len(set(map(yaml_scalar, c))) != len(c):
                raise BadInput("%s: expected distinct scalar values" % at("choices"))
        else:
            number = (int,) if p["type"] == "int" else (int, float)
            for field in ("low", "high"):
                if field not in p:
                    raise BadInput("%s: %s: missing" % (where, field))
                if isinstance(p[field], bool) or not isinstance(p[field], number):
                    raise BadInput("%s: expected %s number" % (at(field), "a whole" if p["type"] == "int" else "a"))
            if not p["low"] < p["high"]:
                raise BadInput("%s: an empty range: low %s is not below high %s" % (at("high"), p["low"], p["high"]))
            p["log"] = p.get("log", False)
            if not isinstance(p["log"], bool):
                raise BadInput("%s: expected true or false" % at("log"))
            if p["log"] and p["low"] <= 0:
                raise BadInput("%s: a log range must be positive (low %s)" % (at("low"), p["low"]))
        p["line"] = item.start_mark.line + 1
        space.append(p)
    return space


def check_space(murk, scenario, sets, space, path):
    """Every key with its bounds (or each choice) through `murk run --check`."""
    for p in space:
        values = p["choices"] if p["type"] == "choice" else [p["low"], p["high"]]
        for v in values:
            try:
                engines.check(murk, scenario, sets + ["%s=%s" % (p["key"], yaml_scalar(v))])
            except BadInput as e:
                why = str(e)
                prefix = "--set %s: " % p["key"]
                raise BadInput("%s:%d: %s" % (path, p["line"], why[len(prefix):] if why.startswith(prefix) else why))


def suggest(trial, space):
    out = {}
    for p in space:
        if p["type"] == "float":
            out[p["key"]] = trial.suggest_float(p["key"], float(p["low"]), float(p["high"]), log=p["log"])
        elif p["type"] == "int":
            out[p["key"]] = trial.suggest_int(p["key"], p["low"], p["high"], log=p["log"])
        else:
            out[p["key"]] = trial.suggest_categorical(p["key"], p["choices"])
    return out


def overlay_text(params, comment):
    lines = ["# " + c for c in comment] + ["%s: %s" % (k, yaml_scalar(v)) for k, v in params.items()]
    return "\n".join(lines) + "\n"


def setting_dir(out, params):
    digest = hashlib.sha1(json.dumps({k: yaml_scalar(v) for k, v in sorted(params.items())}).encode()).hexdigest()
    return os.path.join(out, "runs", "p-" + digest[:10])


class ActiveTrial:
    def __init__(self, trial, params, folder):
        self.trial, self.params, self.folder = trial, params, folder
        self.values = {}  # seed → metric
        self.waiting = False


def flight_value(folder, metric):
    """The metric of a finished flight, or (None, why not)."""
    m = engines.flat_metrics(folder)
    if m is None:
        return None, "no metrics.json"
    if m.get("status") != "ok":
        return None, "status %s" % m.get("status")
    v = m.get(metric)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v):
        return None, "%s is %s" % (metric, v)
    return float(v), None


def take_lock(out):
    path = os.path.join(out, "tune.lock")
    try:
        with open(path) as f:
            pid = int(f.read().strip() or 0)
        os.kill(pid, 0)
        raise BadInput("--out %s: another murk tune (pid %d) is working on this study" % (out, pid))
    except (OSError, ValueError):
        pass
    engines.write_atomically(path, "%d\n" % os.getpid())
    return path


def begin_trial(trial, space, out):
    """A trial's setting and its folder. Parameters the trial already holds keep their values, so a
    trial interrupted before all were suggested gets the rest now, not the scenario's defaults."""
    params = suggest(trial, space)
    folder = setting_dir(out, params)
    os.makedirs(folder, exist_ok=True)
    engines.write_atomically(os.path.join(folder, "setting.yaml"),
                             overlay_text(params, ["trial %d of %s" % (trial.number, out)]))
    return ActiveTrial(trial, params, folder)


def resume(study, optuna, space, seeds, out):
    """An interrupted study's running trials, begun again (their finished flights are reused); the
    flights the kill stopped leave nothing, even if a trial is pruned before it flies them again.
    So does a flight of a trial that had already ended: pruned on its first seed while the next was
    in the air, the kill stopped that one."""
    from optuna.trial import TrialState
    active = [begin_trial(optuna.trial.Trial(study, ft._trial_id), space, out)
              for ft in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))]
    ended = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))
    folders = {at.folder for at in active} | {setting_dir(out, t.params) for t in ended if len(t.params) == len(space)}
    for folder in folders:
        for seed in seeds:
            engines.remove_stale_partials(os.path.join(folder, "seed-%d" % seed))
    return active


def optimise(study, optuna, engine, space, seeds, metric, agg, n_trials, base_run, out):
    """Asks, flies and tells until the study holds n_trials finished trials."""
    from optuna.trial import TrialState
    finished = lambda: len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED,
                                                                      TrialState.FAIL)))
    begin = lambda trial: begin_trial(trial, space, out)
    active = resume(study, optuna, space, seeds, out)
    progress = engines.Progress("tune", n_trials, finished(), unit="trials")
    inflight = {}  # run folder → ActiveTrial

    def settle(at):
        """Feeds a trial its cached flights; True when the trial ended."""
        while not at.waiting and len(at.values) < len(seeds):
            seed = seeds[len(at.values)]
            folder = os.path.join(at.folder, "seed-%d" % seed)
            if not os.path.isdir(folder):
                engine.submit(dict(base_run, seed=seed, folder=folder,
                                   sets=base_run["sets"] + ["%s=%s" % (k, yaml_scalar(v)) for k, v in at.params.items()]))
                inflight[folder] = at
                at.waiting = True
                return False
            value, why = flight_value(folder, metric)
            if value is None:
                at.trial.set_user_attr("failed", "seed %d: %s" % (seed, why))
                study.tell(at.trial, state=TrialState.FAIL)
                return True
            at.values[seed] = value
            at.trial.set_user_attr("seed_%d" % seed, value)
            so_far = AGGREGATES[agg](list(at.values.values()))
            if len(at.values) < len(seeds):
                at.trial.report(so_far, len(at.values) - 1)
                if at.trial.should_prune():
                    study.tell(at.trial, state=TrialState.PRUNED)
                    return True
            else:
                study.tell(at.trial, so_far)
                return True
        return False

    try:
        while True:
            for at in list(active):
                if settle(at):
                    active.remove(at)
                    progress.finished(len(inflight))
            while len(active) < engine.capacity and finished() + len(active) < n_trials:
                at = begin(study.ask())
                active.append(at)
                if settle(at):
                    active.remove(at)
                    progress.finished(len(inflight))
            if not inflight:
                break
            run, outcome = engine.next_done()
            at = inflight.pop(run["folder"])
            at.waiting = False
            if not os.path.isdir(run["folder"]):
                sys.stderr.write("\ntune: trial %d seed %d: murk exited %d without a run folder (see %s)\n" % (
                    at.trial.number, run["seed"], outcome["code"], outcome.get("log") or outcome.get("error")))
                at.trial.set_user_attr("failed", "seed %d: murk exited %d" % (run["seed"], outcome["code"]))
                study.tell(at.trial, state=TrialState.FAIL)
                active.remove(at)
                progress.finished(len(inflight))
    except KeyboardInterrupt:
        engine.stop()
        progress.end()
        sys.stderr.write("tune: stopped; a rerun with the same --out resumes the study\n")
        raise
    progress.end()


def trial_record(t, seeds):
    return {"number": t.number, "state": t.state.name, "value": t.value, "params": t.params,
            "seeds": {str(s): t.user_attrs.get("seed_%d" % s) for s in seeds},
            "failed": t.user_attrs.get("failed")}


def write_results(study, optuna, out, setup, seeds):
    from optuna.trial import TrialState
    trials = study.get_trials(deepcopy=False)
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    summary = {"setup": setup, "created": datetime.datetime.now().isoformat(timespec="seconds"),
               "direction": "minimize", "n_trials": len(trials),
               "states": {s.name: sum(1 for t in trials if t.state == s) for s in TrialState if
                          any(t.state == s for t in trials)},
               "best_value": None, "best_params": None, "best_trial": None, "importance": None,
               "trials": [trial_record(t, seeds) for t in trials]}
    if complete:
        best = study.best_trial
        summary.update(best_value=best.value, best_params=best.params, best_trial=best.number)
        engines.write_atomically(os.path.join(out, "best.yaml"), overlay_text(best.params, [
            "murk tune: trial %d of %s, %s = %.6g over seeds %s" % (
                best.number, setup["scenario"], setup["objective"], best.value, ",".join(map(str, seeds))),
            "apply with: murk run SCENARIO --set-file best.yaml"]))
    plots = []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as ovm
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if complete:
            ax = ovm.plot_optimization_history(study)
            ax.set_ylabel(setup["objective"])
            plots.append(("history.png", ax.figure))
        if len(complete) >= 2 and len(setup["space"]) >= 2:
            try:
                # fANOVA fits a random forest: one seeded evaluator for the figures and the plot
                evaluator = optuna.importance.FanovaImportanceEvaluator(seed=0)
                summary["importance"] = dict(optuna.importance.get_param_importances(study, evaluator=evaluator))
                ax = ovm.plot_param_importances(study, evaluator=optuna.importance.FanovaImportanceEvaluator(seed=0))
                plots.append(("importance.png", ax.figure))
            except (RuntimeError, ValueError) as e:  # e.g. every complete trial has one value
                summary["importance"] = "not computed: %s" % e
    for name, fig in plots:
        fig.set_size_inches(7, 4.2)
        fig.tight_layout()
        partial = os.path.join(out, name + ".partial.png")
        fig.savefig(partial, dpi=90)
        plt.close(fig)
        os.replace(partial, os.path.join(out, name))
    engines.write_atomically(os.path.join(out, "study.json"), json.dumps(summary, indent=2) + "\n")
    from sweep_report import SORT_JS
    keys = [p["key"] for p in setup["space"]]
    rows = "".join("<tr><td>%d</td><td>%s</td><td>%s</td>%s%s</tr>" % (
        t["number"], t["state"], "-" if t["value"] is None else "%.4g" % t["value"],
        "".join("<td>%s</td>" % html.escape(yaml_scalar(t["params"].get(k, "-"))) for k in keys),
        "".join("<td>%s</td>" % ("-" if t["seeds"][str(s)] is None else "%.4g" % t["seeds"][str(s)]) for s in seeds))
        for t in summary["trials"])
    page = """<!doctype html><meta charset="utf-8"><title>murk tune: {scenario}</title>
<style>body{{font-family:sans-serif;margin:1.5em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}} th{{cursor:pointer;background:#eee}}</style>
<h1>murk tune: {scenario}</h1>
<p>Objective {objective} over seeds {seeds} (minimised); best {best}. Apply it with
<code>murk run --set-file best.yaml</code>. Click a column to sort.</p>
<table><thead><tr><th>trial</th><th>state</th><th>value</th>{keys}{seedcols}</tr></thead><tbody>{rows}</tbody></table>
{plots}<script>{js}</script>
""".format(scenario=html.escape(setup["scenario"]), objective=html.escape(setup["objective"]),
           seeds=", ".join(map(str, seeds)),
           best="none" if summary["best_value"] is None else "%.4g (trial %d)" % (summary["best_value"], summary["best_trial"]),
           keys="".join("<th>%s</th>" % html.escape(k) for k in keys),
           seedcols="".join("<th>seed %d</th>" % s for s in seeds), rows=rows,
           plots="".join('<p><img src="%s"></p>' % n for n, _ in plots), js=SORT_JS)
    engines.write_atomically(os.path.join(out, "report.html"), page)
    return summary


def main(argv):
    ap = engines.OneLineParser("murk tune", "docs/scale.md")
    ap.add_argument("scenario")
    ap.add_argument("--space", required=True)
    ap.add_argument("--objective", required=True)
    ap.add_argument("--trials", type=int, required=True)
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--storage")
    ap.add_argument("--study-name", default="murk")
    ap.add_argument("--sampler-seed", type=int, default=1)
    engines.add_run_options(ap)
    a = ap.parse_args(argv)
    engines.install_termination_handler()
    murk = engines.default_binary()
    lock = None
    try:
        sets = engines.check_run_options(a, murk)
        if a.trials < 1:
            raise BadInput("--trials %d: expected at least 1" % a.trials)
        metric, agg = parse_objective(a.objective)
        seeds = engines.check(murk, a.scenario, sets, a.seeds)
        space = load_space(a.space)
        check_space(murk, a.scenario, sets, space, a.space)
        name = os.path.splitext(os.path.basename(a.scenario))[0]
        out = os.path.abspath(a.out or os.path.join(
            "runs", "tune-%s-%s" % (name, datetime.datetime.now().strftime("%Y%m%d-%H%M%S"))))
        engine = engines.make_engine(murk, a.jobs, a.scheduler, a.shared_fs)
        import optuna
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        os.makedirs(out, exist_ok=True)
        lock = take_lock(out)
        setup = {"scenario": os.path.abspath(a.scenario), "set": sets, "objective": "%s:%s" % (metric, agg),
                 "seeds": seeds, "space": [{k: v for k, v in p.items() if k != "line"} for p in space]}
        storage = a.storage or "sqlite:///" + os.path.join(out, "study.db")
        try:
            earlier = len(optuna.create_study(storage=storage, study_name=a.study_name, direction="minimize",
                                              load_if_exists=True).trials)
        except Exception as e:  # sqlalchemy's and optuna's own errors: a bad URL, an unreachable database
            raise BadInput("--storage %s: %s" % (storage, str(e).splitlines()[0]))
        # A resumed study must not redraw its first settings: the sampler's
        # seed goes on with the trials already in the study.
        sampler = optuna.samplers.TPESampler(seed=a.sampler_seed + earlier,
                                             n_startup_trials=min(10, max(3, a.trials // 3)),
                                             constant_liar=engine.capacity > 1)
        pruner = optuna.pruners.MedianPruner(n_startup_trials=3, n_warmup_steps=0)
        study = optuna.load_study(study_name=a.study_name, storage=storage, sampler=sampler, pruner=pruner)
        before = study.user_attrs.get("setup")
        if before is None:
            study.set_user_attr("setup", setup)
        elif before != setup:
            raise BadInput("--out %s: study '%s' was made by another experiment (%s, %s), not mixed with this one" % (
                out, a.study_name, before["scenario"], before["objective"]))
    except BadInput as e:
        sys.stderr.write("murk: %s\n" % e)
        if lock:
            os.remove(lock)
        return 2
    base_run = {"scenario": os.path.abspath(a.scenario), "sets": sets}
    sys.stderr.write("tune: %d trials x %d seeds on %s, storage %s\n" % (a.trials, len(seeds), engine.describe(), storage))
    try:
        optimise(study, optuna, engine, space, seeds, metric, agg, a.trials, base_run, out)
    except KeyboardInterrupt:
        return 130
    finally:
        engine.close()
        os.remove(lock)
    s = write_results(study, optuna, out, setup, seeds)
    print("%s/report.html" % out)
    print("  trials: %s" % ", ".join("%d %s" % (n, k.lower()) for k, n in s["states"].items()))
    if s["best_value"] is not None:
        print("  best: trial %d, %s = %.6g with %s" % (s["best_trial"], setup["objective"], s["best_value"],
                                                       ", ".join("%s=%s" % (k, yaml_scalar(v)) for k, v in s["best_params"].items())))
        print("  overlay: %s/best.yaml" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
