#!/usr/bin/python3
"""Writes plots and report.html into a murk run folder.

    tools/report.py RUN_DIR

The page's header states the scenario, seed, status and what the controller
flew on (state_source).  Below it: the run's safety events (metrics.json
`safety_events`: time, cause, action), the metrics grouped into Flight,
Estimator, Control, Performance and Other (null values hidden), and three
figures, each drawn when its inputs exist:

    flight.png     top-down path and altitude: reference (control.csv),
                   flown (groundtruth.csv) and estimate (estimate.tum)
    tracking.png   tracking error, tilt and thrust command over time
    estimator.png  per-axis error against ground truth with its ±3σ band,
                   ‖error‖, landmarks tracked per camera, D-optimality
    replay.png     a replay (metrics.json `source`): the estimated path from
                   above and from the side with its extent, the landmarks
                   tracked and held per frame, each camera's time offset
                   t̂_d with ±3σ, the CPU per frame; resets (metrics.json
                   `reset_events`) are its events.  Times are seconds since
                   the data's first message (`start_stamp_ns`).
                   (estimator.csv)

Safety events are vertical lines on every time plot.  Last, a grid of sample
frames across the flight (frames/visible_T.png, thermal_T.png; at most eight
rows), with the entropy masks (mask_visible_T.png, mask_thermal_T.png) laid
over their frames as a red tint where they exclude, and a link to video.mp4
when the run has one.

Only metrics.json is required: without it the script names it on one line of
stderr and exits 1.  Needs Debian's python3-matplotlib and python3-numpy (run
with /usr/bin/python3).
"""
import base64
import html
import io
import json
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["axes.formatter.useoffset"] = False  # a hover reads 1.2, not 1e-16 + 1.2
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Metric groups by key prefix, the first match wins; the rest go to "Other".
GROUPS = (
    ("Flight", ("status", "landed", "collisions", "sim_duration", "wall_time", "real_time", "tracking_", "max_",
                "final_", "min_clearance", "distance", "visible_frames", "thermal_frames", "thermal_frozen",
                "frames_")),
    ("Estimator", ("state_source", "drift", "ate_", "nees_", "features_", "dopt", "diverged", "resets",
                   "reset_events", "reinitializations", "time_offset_", "extrinsic_", "estimator_", "landmark_",
                   "path", "imu_noise_", "gravity_", "gyro_bias_")),
    ("Control", ("mpc_", "plan_", "path_length", "grid_path")),
    ("Performance", ("threads", "cpu_s_per_sim_s")),
)
IN_HEADER = ("scenario", "seed", "safety_events")
UNITS = {"m": "m", "s": "s", "ms": "ms", "deg": "°", "percent": "%"}
MAX_FRAME_ROWS = 8


def load_csv(path):
    """A murk CSV as {column name: array}, names without their [unit]; text columns stay strings."""
    lines = path.read_text().splitlines()
    if not lines:
        return {}
    names = [c.split("[")[0].strip(" #") for c in lines[0].split(",")]
    rows = [line.split(",") for line in lines[1:] if line and not line.startswith("#")]
    table = {}
    for i, name in enumerate(names):
        column = [r[i] for r in rows]
        try:
            table[name] = np.array(column, dtype=float)
        except ValueError:
            table[name] = np.array(column)
    table["t"] = table[names[0]] * 1e-9  # timestamps [ns] → sim time [s]
    return table


def min_span(ax, axis, span):
    """Widens the x or y limits to at least `span`, about their middle."""
    lo, hi = getattr(ax, f"get_{axis}lim")()
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        getattr(ax, f"set_{axis}lim")(mid - 0.5 * span, mid + 0.5 * span)


def mark_events(ax, events):
    """Safety events as numbered vertical lines."""
    for i, e in enumerate(events, 1):
        ax.axvline(e["time_s"], color="tab:red", lw=0.9, ls=":")
        ax.text(e["time_s"], 0.98, f" {i}", color="tab:red", fontsize=8, va="top",
                transform=ax.get_xaxis_transform())


def finish(fig, axes, out):
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def flight_plot(control, gt, estimate, events, out):
    fig, (top, side) = plt.subplots(1, 2, figsize=(12, 4.8))
    for label, style, color, path, p in (("reference", "--", "0.45", control, "p_ref_"),
                                         ("flown (ground truth)", "-", "tab:blue", gt, "p_RS_R_"),
                                         ("estimate", "-", "tab:orange", estimate, "p_")):
        if len(path.get("t", ())):
            top.plot(path[p + "x"], path[p + "y"], style, color=color, lw=1.2, label=label)
            side.plot(path["t"], path[p + "z"], style, color=color, lw=1.2, label=label)
    top.plot(gt["p_RS_R_x"][0], gt["p_RS_R_y"][0], "o", color="tab:green", label="start")
    min_span(top, "x", 2.0)
    min_span(top, "y", 2.0)  # a straight flight along x is a line, not a sliver
    x_lo, x_hi = top.get_xlim()
    y_lo, y_hi = top.get_ylim()
    title = "Top-down path"
    if (x_hi - x_lo) > 5.0 * (y_hi - y_lo) or (y_hi - y_lo) > 5.0 * (x_hi - x_lo):
        title += " (axes not to scale)"  # a long straight flight: show its sideways error
    else:
        top.set_aspect("equal", adjustable="datalim")
    top.set(xlabel="x [m]", ylabel="y [m]", title=title)
    min_span(side, "y", 0.5)
    side.set(xlabel="time [s]", ylabel="z [m]", title="Altitude")
    for a in (top, side):
        a.legend(loc="best", fontsize=8)
    mark_events(side, events)
    finish(fig, (top, side), out)


def tracking_plot(control, gt, events, out):
    ref = np.stack([control[f"p_ref_{a}"] for a in "xyz"], axis=1)
    pos = np.stack([control[f"p_{a}"] for a in "xyz"], axis=1)
    # z component of B's z axis in W: 1 − 2(qx² + qy²)
    tilt = np.degrees(np.arccos(np.clip(1.0 - 2.0 * (gt["q_RS_x"] ** 2 + gt["q_RS_y"] ** 2), -1.0, 1.0)))
    fig, axes = plt.subplots(3, 1, figsize=(12, 7), sharex=True)
    axes[0].plot(control["t"], 100.0 * np.linalg.norm(ref - pos, axis=1), color="tab:red")
    axes[0].set(ylabel="‖p_ref − p‖ [cm]", title="Tracking error")
    axes[1].plot(gt["t"], tilt, color="tab:purple")
    axes[1].set(ylabel="tilt [deg]")
    axes[2].plot(control["t"], control["thrust_cmd"], color="tab:orange")
    axes[2].set(ylabel="thrust cmd [N]", xlabel="time [s]")
    for a in axes:
        mark_events(a, events)
    finish(fig, axes, out)


def landmarks_panel(ax, est, t, held):
    """The landmarks each camera's frames updated (and, with `held`, those the state held) over time t."""
    for name, color in (("visible", "tab:blue"), ("thermal", "tab:orange")):
        sel = est["camera"] == name
        if sel.any():
            ax.plot(t[sel], est[f"tracked_{name}"][sel], ".", ms=3, color=color, label=f"{name}: updated" if held else name)
            if held:
                ax.plot(t[sel], est[f"active_{name}"][sel], "-", lw=0.8, color=color, alpha=0.5, label=f"{name}: held")
    ax.set(ylabel="landmarks", title="Landmarks per frame" if held else "Landmarks tracked per frame")
    ax.legend(loc="best", fontsize=8)


def estimator_plot(est, gt, events, out):
    t = est["t"]
    fig, axes = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    # Left: each axis' error against ground truth at the frame's time, with ±3σ.
    for ax, a, color in zip(axes[:, 0], "xyz", ("tab:blue", "tab:green", "tab:purple")):
        err = est[f"p_{a}"] - np.interp(t, gt["t"], gt[f"p_RS_R_{a}"])
        three_sigma = 3.0 * est[f"sigma_p_{a}"]
        ax.fill_between(t, -three_sigma, three_sigma, color="0.85", label="±3σ")
        ax.plot(t, err, color=color, lw=1, label=f"p̂_{a} − p_{a}")
        ax.set(ylabel=f"{a} error [m]")
        ax.legend(loc="upper left", fontsize=8)
    axes[0, 0].set_title("Position error per axis, with ±3σ")
    # Right: the norm, the landmarks each camera's frames updated, D-optimality.
    n = axes[0, 1]
    n.plot(t, est["error_p"], color="tab:red", label="‖p̂ − p‖")
    n.plot(t, 3.0 * np.linalg.norm(np.stack([est[f"sigma_p_{a}"] for a in "xyz"]), axis=0), "--",
           color="0.4", label="3‖σ_p‖")
    n.set(ylabel="[m]", title="Position error")
    n.legend(loc="upper left", fontsize=8)
    landmarks_panel(axes[1, 1], est, t, held=False)
    d = axes[2, 1]
    ok = est["d_optimality"] > 0
    d.semilogy(t[ok], est["d_optimality"][ok], color="tab:green")
    d.yaxis.set_minor_formatter(matplotlib.ticker.LogFormatterSciNotation(minor_thresholds=(2, 1)))
    d.set(xlabel="time [s]", ylabel="det(Σ_pose)^(1/6)", title="D-optimality (Eq. 4)")
    axes[2, 0].set_xlabel("time [s]")
    for a in axes.flat:
        mark_events(a, events)
    finish(fig, axes.flat, out)


def replay_plot(est, estimate, t0, events, out):
    t = est["t"] - t0
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    p = np.stack([estimate["p_x"], estimate["p_y"], estimate["p_z"]])
    extent = p.max(axis=1) - p.min(axis=1)
    for ax, (i, j), title in zip(axes[0], ((0, 1), (0, 2)), ("from above", "from the side")):
        ax.plot(p[i], p[j], color="tab:blue", lw=1)
        ax.plot(p[i, 0], p[j, 0], "o", color="tab:green", label="start")
        ax.plot(p[i, -1], p[j, -1], "s", color="tab:red", label="end")
        for n, e in enumerate(events, 1):
            k = min(np.searchsorted(estimate["t"] - t0, e["time_s"]), p.shape[1] - 1)
            ax.plot(p[i, k], p[j, k], "x", color="tab:red")
            ax.annotate(f" {n}", (p[i, k], p[j, k]), color="tab:red", fontsize=8)
        ax.set(xlabel=f"{'xyz'[i]} [m]", ylabel=f"{'xyz'[j]} [m]", aspect="equal",
               title=f"Estimated path {title}: extent {extent[i]:.2f} × {extent[j]:.2f} m")
        ax.legend(loc="best", fontsize=8)
    landmarks_panel(axes[1, 0], est, t, held=True)
    axes[1, 0].set_xlabel("time [s]")
    d = axes[1, 1]
    for name, color in (("visible", "tab:blue"), ("thermal", "tab:orange")):
        sel = est["camera"] == name
        if sel.any() and "time_offset" in est:
            td, sd = est["time_offset"][sel], est["sigma_time_offset"][sel]
            d.fill_between(t[sel], td - 3 * sd, td + 3 * sd, color=color, alpha=0.2)
            d.plot(t[sel], td, color=color, label=f"{name} t̂_d, ±3σ")
    d.set(xlabel="time [s]", ylabel="[ms]", title="Time offset (stamp − exposure)")
    if "time_offset" in est:  # (replays before murk wrote it have no such column)
        band = np.concatenate([est["time_offset"] - 3 * est["sigma_time_offset"],
                               est["time_offset"] + 3 * est["sigma_time_offset"]])
        band = band[np.isfinite(band)]
        if band.size and np.ptp(np.percentile(band, [2, 98])) > 0:
            d.set_ylim(*np.percentile(band, [2, 98]))
        d.legend(loc="best", fontsize=8)
    for a in axes[1]:
        mark_events(a, events)
    finish(fig, axes.flat, out)


def unit(key):
    """The unit a key's suffix names: tracking_rmse_m → m, time_offset_error_ms_visible → ms."""
    words = [w for w in key.split("_") if w not in ("visible", "thermal", "p50", "p99", "mean", "median")]
    return UNITS.get(words[-1], "") if len(words) > 1 else ""


def format_value(key, v):
    if isinstance(v, dict):  # cpu_s_per_sim_s: a small sub-table
        return table(v)
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        v = f"{v:.4g}"
    elif not isinstance(v, (int, str)):
        v = json.dumps(v)
    return html.escape(f"{v} {unit(key)}".strip())


def table(metrics):
    rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{format_value(k, v)}</td></tr>"
                   for k, v in metrics.items() if v is not None)
    return f"<table>{rows}</table>"


def metrics_html(metrics):
    groups = {name: {} for name, _ in GROUPS}
    groups["Other"] = {}
    for k, v in metrics.items():
        if v is None or k in IN_HEADER:
            continue
        name = next((name for name, prefixes in GROUPS if k.startswith(prefixes)), "Other")
        groups[name][k] = v
    return "".join(f"<section><h3>{name}</h3>{table(g)}</section>" for name, g in groups.items() if g)


def events_html(events, title):
    rows = "".join(f"<tr><td>{i}</td><td>{e['time_s']:g} s</td><td>{html.escape(str(e['cause']))}</td>"
                   f"<td>{html.escape(str(e['action']))}</td></tr>" for i, e in enumerate(events, 1))
    return f"<h2>{title}</h2><table><tr><th>#</th><th>time</th><th>cause</th><th>action</th></tr>{rows}</table>"


def tint(mask_path):
    """A mask as a data-URI PNG to lay over its frame: red where the mask excludes, clear where it allows."""
    allowed = plt.imread(mask_path)  # 8-bit grey → [0, 1]
    allowed = allowed[..., 0] if allowed.ndim == 3 else allowed
    rgba = np.zeros(allowed.shape + (4,))
    rgba[..., 0], rgba[..., 3] = 1.0, 0.45 * (1.0 - allowed)
    png = io.BytesIO()
    plt.imsave(png, rgba, format="png")
    return "data:image/png;base64," + base64.b64encode(png.getvalue()).decode()


def frames_html(run):
    """Up to MAX_FRAME_ROWS sample times, evenly chosen: visible | thermal, masks laid over their frame."""
    frames = run / "frames"
    shots = {}  # time [s] → {camera: file name}
    for f in frames.glob("*.png") if frames.is_dir() else ():
        m = re.fullmatch(r"(visible|thermal|mask_visible|mask_thermal)_(\d+\.\d+)", f.stem)
        if m:
            shots.setdefault(float(m[2]), {})[m[1]] = f.name
    if not shots:
        return ""
    times = sorted(shots)
    times = [times[i] for i in sorted(set(np.linspace(0, len(times) - 1, MAX_FRAME_ROWS).round().astype(int)))]
    masked = any(k.startswith("mask") for s in shots.values() for k in s)
    rows = []
    for t in times:
        cells = []
        for camera in ("visible", "thermal"):
            name, mask = shots[t].get(camera), shots[t].get(f"mask_{camera}")
            img = f'<img src="frames/{name}" alt="{camera} at {t:g} s">' if name else ""
            if img and mask:
                img += f'<img class="mask" src="{tint(frames / mask)}" alt="mask_{camera}">'
            cells.append(f'<td><div class="frame">{img}</div></td>')
        rows.append(f"<tr><th>{t:g} s</th>{''.join(cells)}</tr>")
    note = " Red tint: outside the entropy mask (no features are taken there)." if masked else ""
    return (f"<h2>Frames</h2><p>{len(times)} of {len(shots)} sample times.{note}</p>"
            f"<table class=frames><tr><th>time</th><th>visible</th><th>thermal</th></tr>{''.join(rows)}</table>")


def write_html(run, metrics, events, images):
    state_source = metrics.get("state_source")
    if state_source is None and (run / "config.yaml").is_file():  # runs from before metrics had it
        m = re.search(r"^\s*state_source:\s*(\S+)", (run / "config.yaml").read_text(), re.M)
        state_source = m and m[1]
    status = str(metrics.get("status") or "?")
    header = [f'status <b class="{"ok" if status == "ok" else "bad"}">{html.escape(status)}</b>']
    if "source" not in metrics:
        header.append(f"controller flies on <b>{html.escape(str(state_source or 'unknown'))}</b>")
    links = ["config.yaml", "metrics.json", "estimator.log", "video.mp4"]
    header += [f'<a href="{f}">{f}</a>' for f in links if (run / f).is_file()]
    title = html.escape(f"replay of {metrics['source']}" if "source" in metrics else
                        f"{metrics.get('scenario', run.name)}, seed {metrics.get('seed', '?')}")
    imgs = "".join(f'<p><img src="{i}" alt="{i}"></p>' for i in images)
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>murk run {title}</title>
<style>body{{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}}
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:left;vertical-align:top}}
td td{{border:none;padding:0 8px 0 0}}.groups{{display:flex;flex-wrap:wrap;gap:0 2em}}
h3{{margin-bottom:.3em}}.ok{{color:#080}}.bad{{color:#b00}}img{{max-width:100%}}
.frame{{position:relative;width:440px}}.frame img{{display:block;width:100%}}
.frame .mask{{position:absolute;top:0;left:0;height:100%}}</style></head>
<body><h1>murk run: {title}</h1>
<p>{" &middot; ".join(header)}</p>
{events_html(events, "Resets" if "source" in metrics else "Safety events") if events else ""}
<h2>Metrics</h2><div class="groups">{metrics_html(metrics)}</div>
{imgs}
{frames_html(run)}
</body></html>
"""
    (run / "report.html").write_text(page, encoding="utf-8")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: tools/report.py RUN_DIR")
    run = Path(sys.argv[1])
    try:
        metrics = json.loads((run / "metrics.json").read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"report.py: {run / 'metrics.json'}: {getattr(e, 'strerror', None) or e}")
    events = metrics.get("safety_events") or []
    replay = "source" in metrics
    if replay:  # a replay's events are its resets, each followed by the in-motion re-initialisation
        events = [{"time_s": round(e["t"], 3), "cause": e["cause"], "action": "re-initialised in motion"}
                  for e in metrics.get("reset_events") or []]
    control, gt, est = (load_csv(run / f"{name}.csv") if (run / f"{name}.csv").is_file() else {}
                        for name in ("control", "groundtruth", "estimator"))
    estimate = {}  # estimate.tum: t [s] x y z qx qy qz qw
    if (run / "estimate.tum").is_file():
        estimate = dict(zip(("t", "p_x", "p_y", "p_z"), np.loadtxt(run / "estimate.tum", ndmin=2).T))
    images = []
    if len(control.get("t", ())) > 1 and len(gt.get("t", ())) > 1:
        flight_plot(control, gt, estimate, events, run / "flight.png")
        tracking_plot(control, gt, events, run / "tracking.png")
        images += ["flight.png", "tracking.png"]
    if len(est.get("t", ())) > 1 and len(gt.get("t", ())) > 1:
        estimator_plot(est, gt, events, run / "estimator.png")
        images.append("estimator.png")
    if replay and len(est.get("t", ())) > 1 and len(estimate.get("t", ())) > 1:
        replay_plot(est, estimate, metrics.get("start_stamp_ns", 0) * 1e-9, events, run / "replay.png")
        images.append("replay.png")
    write_html(run, metrics, events, images)
    print(run / "report.html")


if __name__ == "__main__":
    main()
