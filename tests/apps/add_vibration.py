"""Adds a real vehicle's IMU vibration to a murk recording:
  add_vibration.py EUROC RECORDING OUT HIGHPASS_HZ
The EuRoC flight's IMU from 30 to 130 s, above HIGHPASS_HZ (a zero-phase
4th-order Butterworth high-pass: the vibration, without the vehicle's own
manoeuvres below it), axes mapped to murk's body frame (EuRoC's IMU x up,
y left, z back: murk's z, y, -x), added sample by sample to RECORDING's
imu0.  OUT gets the sum and links to the rest; RECORDING is not touched."""
import os
import shutil
import sys

import numpy as np
from scipy.signal import butter, filtfilt


def main(euroc, recording, out, highpass_hz):
    e = np.loadtxt(os.path.join(euroc, "mav0/imu0/data.csv"), delimiter=",", comments="#")
    t = (e[:, 0] - e[0, 0]) * 1e-9
    e = e[(t >= 30) & (t < 130)]
    b, a = butter(4, highpass_hz / 100.0, "highpass")
    vibration = np.stack([filtfilt(b, a, e[:, c]) for c in range(1, 7)], 1)
    axis, sign = [2, 1, 0], [-1, 1, 1]
    os.makedirs(os.path.join(out, "mav0/imu0"))
    for name in os.listdir(recording):
        if name != "mav0":
            os.symlink(os.path.abspath(os.path.join(recording, name)), os.path.join(out, name))
    for name in os.listdir(os.path.join(recording, "mav0")):
        if name != "imu0":
            os.symlink(os.path.abspath(os.path.join(recording, "mav0", name)), os.path.join(out, "mav0", name))
    shutil.copy(os.path.join(recording, "mav0/imu0/sensor.yaml"), os.path.join(out, "mav0/imu0"))
    path = os.path.join(recording, "mav0/imu0/data.csv")
    header = open(path).readline()
    d = np.loadtxt(path, delimiter=",", comments="#")
    n = min(len(d), len(vibration))
    for k in range(3):
        d[:n, 1 + k] += sign[k] * vibration[:n, axis[k]]
        d[:n, 4 + k] += sign[k] * vibration[:n, 3 + axis[k]]
    with open(os.path.join(out, "mav0/imu0/data.csv"), "w") as f:
        f.write(header)
        np.savetxt(f, d, fmt=["%d"] + ["%.17g"] * 6, delimiter=",")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]))
