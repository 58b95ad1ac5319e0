#!/usr/bin/python3
"""Writes plots and report.html into a murk run folder.

    tools/report.py RUN_DIR

Reads metrics.json, control.csv and groundtruth.csv; writes flight.png
(top-down path and altitude, reference against flown) and tracking.png
(tracking error, tilt and thrust command over time), estimator.png when the
run has estimator.csv (estimate against ground truth, error with its 3σ,
tracked landmarks per camera, D-optimality), and shows the latest sample
frame of each camera when the run wrote frames/.  Needs Debian's
python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import html
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_csv(path):
    return np.loadtxt(path, delimiter=",", comments="#", ndmin=2)


def flight_plot(control, out):
    t = (control[:, 0] - control[0, 0]) * 1e-9
    ref, pos = control[:, 1:4], control[:, 4:7]
    fig, (top, side) = plt.subplots(1, 2, figsize=(11, 4.5))
    top.plot(ref[:, 0], ref[:, 1], "--", color="0.5", label="reference")
    top.plot(pos[:, 0], pos[:, 1], color="tab:blue", label="flown (ground truth)")
    top.plot(pos[0, 0], pos[0, 1], "o", color="tab:green", label="start")
    top.set(xlabel="x [m]", ylabel="y [m]", title="Top-down path", aspect="equal")
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3)
    side.plot(t, ref[:, 2], "--", color="0.5", label="reference")
    side.plot(t, pos[:, 2], color="tab:blue", label="flown")
    side.set(xlabel="time [s]", ylabel="z [m]", title="Altitude")
    side.legend(loc="best", fontsize=8)
    side.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def tracking_plot(control, groundtruth, out):
    t = (control[:, 0] - control[0, 0]) * 1e-9
    err = np.linalg.norm(control[:, 1:4] - control[:, 4:7], axis=1)
    tg = (groundtruth[:, 0] - groundtruth[0, 0]) * 1e-9
    qw, qx, qy = groundtruth[:, 4], groundtruth[:, 5], groundtruth[:, 6]
    # z component of B's z axis in W: 1 − 2(qx² + qy²)
    tilt = np.degrees(np.arccos(np.clip(1.0 - 2.0 * (qx**2 + qy**2), -1.0, 1.0)))
    del qw
    fig, axes = plt.subplots(3, 1, figsize=(11, 7), sharex=True)
    axes[0].plot(t, err * 100.0, color="tab:red")
    axes[0].set(ylabel="‖p_ref − p‖ [cm]", title="Tracking error")
    axes[1].plot(tg, tilt, color="tab:purple")
    axes[1].set(ylabel="tilt [deg]")
    axes[2].plot(t, control[:, 10], color="tab:orange")
    axes[2].set(ylabel="thrust cmd [N]", xlabel="time [s]")
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def load_estimator_csv(path):
    # Column 1 is the camera's name: read it apart from the numbers.
    rows = [line.split(",") for line in path.read_text().splitlines() if line and not line.startswith("#")]
    if not rows:
        return None, None
    cameras = np.array([r[1] for r in rows])
    numbers = np.array([[float(v) for i, v in enumerate(r) if i != 1] for r in rows])
    return cameras, numbers  # numbers: the csv's columns without column 1


def estimator_plot(cameras, est, groundtruth, out):
    t0 = groundtruth[0, 0]
    t = (est[:, 0] - t0) * 1e-9
    p = est[:, 11:14]
    sigma = est[:, 21:24]
    err = est[:, 24]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    pos = axes[0, 0]
    tg = (groundtruth[:, 0] - t0) * 1e-9
    for i, (axis, color) in enumerate((("x", "tab:blue"), ("y", "tab:green"), ("z", "tab:purple"))):
        pos.plot(tg, groundtruth[:, 1 + i], color=color, lw=2.5, alpha=0.35, label=f"{axis} ground truth")
        pos.plot(t, p[:, i], "--", color=color, lw=1, label=f"{axis} estimate")
    pos.set(xlabel="time [s]", ylabel="[m]", title="Position: estimate (dashed) and ground truth")
    pos.legend(loc="best", fontsize=7, ncol=3)
    e = axes[0, 1]
    e.plot(t, err, color="tab:red", label="‖p̂ − p‖")
    e.plot(t, 3.0 * np.linalg.norm(sigma, axis=1), "--", color="0.4", label="3σ (‖σ_xyz‖)")
    e.set(xlabel="time [s]", ylabel="[m]", title="Position error")
    e.legend(loc="best", fontsize=8)
    k = axes[1, 0]
    for name, col, color in (("visible", 2, "tab:blue"), ("thermal", 3, "tab:orange")):
        sel = cameras == name
        if sel.any():
            k.plot(t[sel], est[sel, col], ".", ms=2, color=color, label=f"{name}: tracked")
    k.set(xlabel="time [s]", ylabel="landmarks", title="Landmarks updated per frame")
    k.legend(loc="best", fontsize=8)
    d = axes[1, 1]
    ok = est[:, 9] > 0
    d.semilogy(t[ok], est[ok, 9], color="tab:green")
    d.set(xlabel="time [s]", ylabel="det(Σ_pose)^(1/6)", title="D-optimality (Eq. 4)")
    for a in axes.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def write_html(run, metrics, images):
    rows = "\n".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(format_value(v))}</td></tr>"
        for k, v in metrics.items())
    imgs = "\n".join(f'<p><img src="{i}" alt="{i}"></p>' for i in images)
    status = metrics.get("status", "?")
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>murk run {html.escape(str(metrics.get("scenario", "")))}</title>
<style>body{{font-family:sans-serif;max-width:1250px;margin:2em auto}}
table{{border-collapse:collapse}}td{{border:1px solid #ccc;padding:2px 10px}}
.ok{{color:#080}}.bad{{color:#b00}}img{{max-width:100%}}</style></head>
<body><h1>murk run: {html.escape(str(metrics.get("scenario", run.name)))}</h1>
<p>Status: <b class="{'ok' if status == 'ok' else 'bad'}">{html.escape(status)}</b>
&middot; <a href="config.yaml">effective configuration</a>
&middot; <a href="metrics.json">metrics.json</a></p>
<table>{rows}</table>
{imgs}
</body></html>
"""
    (run / "report.html").write_text(page, encoding="utf-8")


def format_value(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: tools/report.py RUN_DIR")
    run = Path(sys.argv[1])
    metrics = json.loads((run / "metrics.json").read_text())
    control = load_csv(run / "control.csv")
    groundtruth = load_csv(run / "groundtruth.csv")
    images = []
    if len(control) > 1 and len(groundtruth) > 1:
        flight_plot(control, run / "flight.png")
        tracking_plot(control, groundtruth, run / "tracking.png")
        images = ["flight.png", "tracking.png"]
    if (run / "estimator.csv").is_file() and len(groundtruth) > 1:
        cameras, est = load_estimator_csv(run / "estimator.csv")
        if est is not None and len(est) > 1:
            estimator_plot(cameras, est, groundtruth, run / "estimator.png")
            images.append("estimator.png")
    # Sample camera frames (output.frames_every_s): the latest of each camera.
    frames = run / "frames"
    if frames.is_dir():
        for camera in ("visible", "thermal"):
            shots = sorted(frames.glob(f"{camera}_*.png"))
            if shots:
                images.append(str(shots[-1].relative_to(run)))
    write_html(run, metrics, images)
    print(f"{run / 'report.html'}")


if __name__ == "__main__":
    main()
