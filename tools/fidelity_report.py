"""The report of `murk fidelity`: fidelity.png and report.html from the
fidelity.json in the folder given (apps/cli/fidelity_command.h)."""
import html
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(folder):
    with open(os.path.join(folder, "fidelity.json")) as f:
        j = json.load(f)
    names = {"a": "A: " + os.path.basename(j["a"]["path"].rstrip("/")),
             "b": "B: " + os.path.basename(j["b"]["path"].rstrip("/"))}
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    for col, (sensor, unit) in enumerate((("accel", "(m/s²)²/Hz"), ("gyro", "(rad/s)²/Hz"))):
        for k in ("a", "b"):
            p = j["imu"]["psd_all"][k]
            f = np.arange(len(p[sensor])) * p["df_hz"]
            ax[0, col].semilogy(f[1:], np.asarray(p[sensor])[1:], label=names[k])
        ax[0, col].set_title(f"{sensor} PSD, sum over axes")
        ax[0, col].set_xlabel("frequency (Hz)")
        ax[0, col].set_ylabel(unit)
        ax[0, col].legend()
        ax[0, col].grid(True, which="both", alpha=0.3)
    for k in ("a", "b"):
        a = j["imu"]["allan"][k]
        if not a["tau_s"]:
            continue
        for axis, style in zip(range(3), ("-", "--", ":")):
            ax[1, 0].loglog(a["tau_s"], a["gyro"][axis], style, color="C0" if k == "a" else "C1",
                            label=f"{names[k]} gyro" if axis == 0 else None)
    ax[1, 0].set_title("Allan deviation of the static segment (gyro x—, y--, z:)")
    ax[1, 0].set_xlabel("τ (s)")
    ax[1, 0].set_ylabel("rad/s")
    ax[1, 0].grid(True, which="both", alpha=0.3)
    if ax[1, 0].lines:
        ax[1, 0].legend()
    tracks = {(k, cam): j["images"][cam][k]["track_lengths"] for k in ("a", "b") for cam in ("visible", "thermal")
              if j["images"][cam][k] and j["images"][cam][k]["track_lengths"]}
    longest = max((max(t) for t in tracks.values()), default=2)
    bins = np.linspace(1, longest + 1, min(40, int(longest) + 1))
    for (k, cam), t in tracks.items():
        ax[1, 1].hist(t, bins=bins, histtype="step", density=True, label=f"{names[k]} {cam}")
    ax[1, 1].set_title("KLT track lengths")
    ax[1, 1].set_xlabel("frames")
    if ax[1, 1].patches:
        ax[1, 1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fidelity.png"), dpi=90)

    rows = "".join(
        f"<tr><td>{b['sensor']}</td><td>{b['lo_hz']:g}–{b['hi_hz']:g} Hz</td>"
        f"<td>{b['rms_a']:.4g}</td><td>{b['rms_b']:.4g}</td><td>{b['ratio']:.3g}</td></tr>"
        for b in j["imu"]["bands"] if b["axis"] == "all")
    timing = "".join(
        f"<tr><td>{html.escape(s)}</td><td>{k}</td><td>{1e3 * t['median_s']:.3f}</td>"
        f"<td>{1e3 * t['jitter_p99_s']:.3f}</td><td>{100 * t['gaps_share']:.1f}</td></tr>"
        for s, v in j["timing"].items() for k, t in v.items() if t)
    images = "".join(
        f"<tr><td>{cam}</td><td>{k}</td><td>{c['frames']}</td><td>{c['gradient_energy_median']:.4g}</td>"
        f"<td>{c['laplacian_variance_median']:.4g}</td><td>{c['track_length_frames']['median']:.1f}</td></tr>"
        for cam, v in j["images"].items() for k, c in v.items() if c)
    page = f"""<!doctype html><meta charset="utf-8"><title>murk fidelity</title>
<h1>Sensor fidelity</h1>
<p>{html.escape(names['a'])} ({html.escape(j['a']['path'])}, {j['a']['span_s'][0]:g}–{j['a']['span_s'][1]:g} s)<br>
{html.escape(names['b'])} ({html.escape(j['b']['path'])}, {j['b']['span_s'][0]:g}–{j['b']['span_s'][1]:g} s)</p>
<h2>IMU band rms, root sum of squares over the axes</h2>
<table border=1 cellpadding=4><tr><th>sensor</th><th>band</th><th>A</th><th>B</th><th>B/A</th></tr>{rows}</table>
<img src="fidelity.png" width="100%">
<h2>Images</h2>
<table border=1 cellpadding=4><tr><th>camera</th><th></th><th>frames</th><th>gradient energy</th>
<th>Laplacian variance</th><th>median track (frames)</th></tr>{images}</table>
<h2>Sample timing</h2>
<table border=1 cellpadding=4><tr><th>stream</th><th></th><th>median Δt (ms)</th><th>jitter p99 (ms)</th>
<th>gaps (%)</th></tr>{timing}</table>
"""
    with open(os.path.join(folder, "report.html"), "w") as f:
        f.write(page)


if __name__ == "__main__":
    main(sys.argv[1])
