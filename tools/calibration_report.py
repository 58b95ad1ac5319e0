#!/usr/bin/python3
"""Writes the plots and report.html of a `murk calibrate` folder.

    tools/calibration_report.py CALIB_DIR

Reads calibration.json (one camera, or {"cameras": [...]} with the stereo
extrinsics), residuals.csv (camera, view, corner_id, u_px, v_px, du_px,
dv_px, inlier) and views.csv; writes

    residuals.png   per camera, the reprojection errors (du, dv) of every
                    corner, inliers and the outliers the solve removed, with
                    the circle of the RMS
    coverage.png    per camera, a heat map of the detected corners over the
                    image (corners per 16x16 px cell)
    report.html     the parameters with their 1 sigma, OpenCV's and the
                    reference's figures, the plots, the per-view RMS and the
                    worst views (worst_view_*.png, drawn by murk)

or, for `murk calibrate imu` (calibration.json with R_B_C, and rates.csv:
stamp_ns, the camera's rates in the IMU frame, the gyro's at the solution),

    rates.png       per IMU axis, the camera's rate against the gyro's, and
                    their difference
    report.html     the rotation and time offset with their 1 sigma, the
                    first guesses, the reference's figures and the plot

Needs Debian's python3-matplotlib and python3-numpy (/usr/bin/python3).
"""
import html
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_residuals(path):
    """residuals.csv as {camera: dict of arrays}."""
    rows = [line.split(",") for line in path.read_text().splitlines()[1:] if line]
    out = {}
    for cam in sorted({r[0] for r in rows}):
        sel = [r for r in rows if r[0] == cam]
        out[cam] = {
            "u": np.array([float(r[3]) for r in sel]),
            "v": np.array([float(r[4]) for r in sel]),
            "du": np.array([float(r[5]) for r in sel]),
            "dv": np.array([float(r[6]) for r in sel]),
            "inlier": np.array([r[7] == "1" for r in sel]),
        }
    return out


def plot_residuals(cams, residuals, out):
    fig, axes = plt.subplots(1, len(cams), figsize=(5.2 * len(cams), 5), squeeze=False)
    for ax, cam in zip(axes[0], cams):
        r = residuals[cam["camera"]]
        i = r["inlier"]
        ax.scatter(r["du"][i], r["dv"][i], s=3, alpha=0.4, label=f"inliers ({i.sum()})")
        lim_clip = 10 * cam["rms_px"]
        ax.scatter(np.clip(r["du"][~i], -lim_clip, lim_clip), np.clip(r["dv"][~i], -lim_clip, lim_clip), s=10, c="m",
                   marker="x", label=f"outliers ({(~i).sum()}, clipped at 10 x RMS)")
        rms = cam["rms_px"]
        t = np.linspace(0, 2 * np.pi, 200)
        ax.plot(rms * np.cos(t), rms * np.sin(t), "k--", lw=1, label=f"RMS {rms:.3f} px")
        # The outliers too, up to 10 × RMS (beyond it they sit on the border).
        worst = np.abs(np.concatenate([r["du"], r["dv"]])).max(initial=0.0)
        lim = 1.05 * max(4 * rms, min(worst, 10 * rms), 0.5)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(lim, -lim)  # image v down
        ax.set_aspect("equal")
        ax.set_xlabel("du [px]")
        ax.set_ylabel("dv [px]")
        ax.set_title(f"{cam['camera']}: reprojection errors")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_coverage(cams, residuals, out):
    fig, axes = plt.subplots(1, len(cams), figsize=(6 * len(cams), 4.4), squeeze=False)
    for ax, cam in zip(axes[0], cams):
        r = residuals[cam["camera"]]
        w, h = cam["resolution"]
        counts, _, _ = np.histogram2d(r["v"], r["u"], bins=[max(1, h // 16), max(1, w // 16)],
                                      range=[[0, h], [0, w]])
        im = ax.imshow(counts, extent=[0, w, h, 0], cmap="viridis", interpolation="nearest")
        fig.colorbar(im, ax=ax, label="corners per 16x16 px cell")
        empty = (counts == 0).mean()
        ax.set_title(f"{cam['camera']}: corner coverage ({100 * (1 - empty):.0f} % of cells)")
        ax.set_xlabel("u [px]")
        ax.set_ylabel("v [px]")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def fmt(values, digits=4):
    return ", ".join(f"{v:.{digits}g}" for v in values)


def camera_table(cam):
    rows = [("murk", cam["intrinsics"], cam["distortion"], f"{cam['rms_px']:.4f}"),
            ("1 sigma", cam["sigma"]["intrinsics"], cam["sigma"]["distortion"], ""),
            ("OpenCV", cam["opencv"]["intrinsics"], cam["opencv"]["distortion"], f"{cam['opencv']['rms_px']:.4f}")]
    if "reference" in cam:
        rows.append(("reference", cam["reference"]["intrinsics"], cam["reference"]["distortion"], ""))
    body = "".join(f"<tr><td>{n}</td><td>{fmt(k, 7)}</td><td>{fmt(d, 5)}</td><td>{rms}</td></tr>"
                   for n, k, d, rms in rows)
    return (f"<h2>{html.escape(cam['camera'])} ({html.escape(cam['model'])}, {cam['resolution'][0]}x"
            f"{cam['resolution'][1]})</h2><p>{cam['views_used']} views of {cam['images']} images, "
            f"{cam['corners_used']} corners, {cam['outliers_removed']} outliers removed</p>"
            f"<table><tr><th></th><th>fu, fv, cu, cv [px]</th><th>distortion</th><th>RMS px</th></tr>{body}</table>")


def views_table(folder):
    rows = [line.split(",") for line in (folder / "views.csv").read_text().splitlines()[1:] if line]
    body = "".join(f"<tr><td>{html.escape(r[0])}</td><td>{html.escape(r[1])}</td><td>{r[3]}</td>"
                   f"<td>{float(r[4]):.3f}</td><td>{r[5]}</td></tr>" for r in rows)
    return ("<h2>Views</h2><table><tr><th>camera</th><th>view</th><th>corners</th><th>RMS px</th>"
            f"<th>outliers</th></tr>{body}</table>")


def stereo_html(calib):
    if "baseline_m" not in calib:
        return ""
    s = (f"<h2>Extrinsics T_cam0_cam1</h2><p>rotation [{fmt(calib['rotation_deg'])}] deg "
         f"(1 sigma [{fmt(calib['rotation_sigma_deg'], 2)}]), translation [{fmt(calib['translation_m'])}] m "
         f"(1 sigma [{fmt(calib['translation_sigma_m'], 2)}]), baseline {1000 * calib['baseline_m']:.2f} mm "
         f"&plusmn; {1000 * calib['baseline_sigma_m']:.2f} mm")
    if "reference_baseline_m" in calib:
        s += f"; reference {1000 * calib['reference_baseline_m']:.2f} mm"
    return s + "</p>"


def plot_rates(path, out):
    r = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    t = (r[:, 0] - r[0, 0]) * 1e-9
    fig, axes = plt.subplots(4, 1, figsize=(11, 9), sharex=True)
    for k, name in enumerate("xyz"):
        axes[k].plot(t, r[:, 4 + k], lw=1.2, label="gyro - bias, at stamp - time offset")
        axes[k].plot(t, r[:, 1 + k], ".", ms=2.5, label="camera (target poses), rotated into the IMU frame")
        axes[k].set_ylabel(f"omega_{name} [rad/s]")
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    for k, name in enumerate("xyz"):
        axes[3].plot(t, r[:, 1 + k] - r[:, 4 + k], lw=0.8, label=name)
    axes[3].set_ylabel("camera - gyro [rad/s]")
    axes[3].set_xlabel("time [s]")
    axes[3].grid(alpha=0.3)
    axes[3].legend(loc="upper right", fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def imu_page(calib):
    deg = 180 / np.pi
    rows = [("murk (Ceres)", f"{1e3 * calib['time_offset_s']:+.3f} &plusmn; {1e3 * calib['time_offset_sigma_s']:.3f}",
             f"[{fmt([deg * v for v in calib['rotation_rpy_rad']], 6)}] &plusmn; [{fmt(calib['rotation_sigma_deg'], 2)}]"),
            ("correlation (first guess)", f"{1e3 * calib['correlation_offset_s']:+.3f} (rho {calib['correlation']:.4f})",
             "")]
    if "reference" in calib:
        ref = calib["reference"]
        rows.append(("reference", f"{1e3 * ref['time_offset_s']:+.3f}",
                     f"[{fmt([deg * v for v in ref['rotation_rpy_rad']], 6)}]"))
        rows.append(("murk - reference", f"{1e3 * ref['time_offset_error_s']:+.3f}",
                     f"{ref['rotation_error_deg']:.4f} deg apart"))
    body = "".join(f"<tr><td>{n}</td><td>{a}</td><td>{b}</td></tr>" for n, a, b in rows)
    return (f"<h2>{html.escape(calib['camera'])} to the IMU</h2><p>{calib['frames_used']} target poses of "
            f"{calib['images']} images ({calib['frames_poor']} poor views dropped), {calib['imu_samples']} IMU samples, "
            f"{calib['pairs_used']} frame pairs ({calib['pairs_dropped']} dropped), RMS {calib['rms_rad']:.5f} rad; "
            f"intrinsics from {html.escape(calib['intrinsics_from'])}, translation from "
            f"{html.escape(calib['translation_from'])} (not calibrated)</p>"
            f"<table><tr><th></th><th>time offset [ms] (stamp - exposure)</th>"
            f"<th>rotation roll, pitch, yaw [deg] (murk's camera mount)</th></tr>{body}</table>"
            f"<p>gyro bias [{fmt(calib['gyro_bias_rad_s'])}] rad/s</p>"
            '<h2>Rates</h2><img src="rates.png">')


def write_page(folder, title, body):
    (folder / "report.html").write_text(f"""<!doctype html>
<html><head><meta charset="utf-8"><title>murk calibration</title>
<style>body{{font-family:sans-serif;margin:1.5em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}} img{{max-width:100%;margin:4px}}</style>
</head><body><h1>murk calibration: {html.escape(title)}</h1>
{body}
</body></html>
""")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: calibration_report.py CALIB_DIR")
    folder = Path(sys.argv[1])
    calib = json.loads((folder / "calibration.json").read_text())
    if "R_B_C" in calib:
        plot_rates(folder / "rates.csv", folder / "rates.png")
        write_page(folder, f"camera-IMU, {calib['target']}", imu_page(calib))
        return
    cams = calib.get("cameras", [calib])
    residuals = load_residuals(folder / "residuals.csv")
    plot_residuals(cams, residuals, folder / "residuals.png")
    plot_coverage(cams, residuals, folder / "coverage.png")
    worst = "".join(f'<img src="{p.name}">' for p in sorted(folder.glob("worst_view_*.png")))
    write_page(folder, calib.get("target", ""), f"""{''.join(camera_table(c) for c in cams)}
{stereo_html(calib)}
<h2>Reprojection errors</h2><img src="residuals.png">
<h2>Coverage</h2><img src="coverage.png">
<h2>Worst views (errors x20; magenta: outliers)</h2>{worst}
{views_table(folder)}
""")


if __name__ == "__main__":
    main()
