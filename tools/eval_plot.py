"""The figure of `murk eval --plot FILE.png`: top view of both trajectories
(the estimate aligned), the ATE over time, the RPE's distribution.

usage: eval_plot.py DATA.json OUT.png   (DATA written by apps/cli/eval_command.cc)
"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main(data_file, out_file):
    with open(data_file) as f:
        d = json.load(f)
    gt, est = np.array(d["gt"]), np.array(d["est"])
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    ax[0].plot(gt[:, 0], gt[:, 1], "k-", label="ground truth")
    ax[0].plot(est[:, 0], est[:, 1], "C0-", label="estimate (aligned)")
    ax[0].set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    ax[0].set_aspect("equal", adjustable="datalim")
    ax[0].legend()
    ax[0].set_title("top view")
    ax[1].plot(d["t"], d["ate"], "C3-")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("position error [m]")
    ax[1].set_title("ATE: RMSE %.4f m" % float(np.sqrt(np.mean(np.square(d["ate"])))))
    if d["rpe_trans"]:
        ax[2].hist(d["rpe_trans"], bins=40, color="C2")
    ax[2].set_xlabel("translation error [m]")
    ax[2].set_ylabel("pairs")
    ax[2].set_title(d["rpe_label"])
    fig.suptitle(d["title"], fontsize=9)
    fig.tight_layout()
    partial = out_file + ".partial.png"
    fig.savefig(partial, dpi=90)
    os.replace(partial, out_file)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
