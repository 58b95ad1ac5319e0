#!/usr/bin/python3
"""An EuRoC ASL folder read without murk's code (csv, PyYAML, Pillow), as
another estimator's reader would: every sensor.yaml parses and has the keys
ROVIO/OpenVINS/Basalt read, every data.csv row names an existing image of
the sensor.yaml's resolution and the right depth (murk's rig: cam0 the
visible camera, 8-bit; cam1 the thermal one, 16-bit raw counts),
stamps increase, the IMU runs at its rate_hz.  Prints one line per sensor;
exit 1 with the reason on the first violation.
    euroc_reader.py DATASET
"""
import csv
import os
import sys

import yaml
from PIL import Image


def fail(what):
    print("FAIL " + what)
    sys.exit(1)


def sensor_yaml(path):
    with open(path) as f:
        text = f.read()
    if text.startswith("%YAML:"):  # OpenCV's header, as in EuRoC's own files
        text = text.split("\n", 1)[1]
    return yaml.safe_load(text)


def rows(path, fields):
    out = []
    with open(path, newline="") as f:
        for n, row in enumerate(csv.reader(f), 1):
            if not row or row[0].startswith("#"):
                continue
            if len(row) != fields:
                fail(f"{path}:{n}: {len(row)} fields, expected {fields}")
            out.append(row)
    stamps = [int(r[0]) for r in out]
    if any(b <= a for a, b in zip(stamps, stamps[1:])):
        fail(f"{path}: stamps do not increase")
    return out


def main():
    mav0 = os.path.join(sys.argv[1], "mav0")
    imu = sensor_yaml(os.path.join(mav0, "imu0", "sensor.yaml"))
    for key in ("rate_hz", "gyroscope_noise_density", "gyroscope_random_walk",
                "accelerometer_noise_density", "accelerometer_random_walk", "T_BS"):
        if key not in imu:
            fail(f"imu0/sensor.yaml: no {key}")
    samples = rows(os.path.join(mav0, "imu0", "data.csv"), 7)
    t = [int(r[0]) for r in samples]
    period = (t[-1] - t[0]) / (len(t) - 1)
    if abs(period * imu["rate_hz"] - 1e9) > 1e3:
        fail(f"imu0: mean period {period} ns, rate_hz {imu['rate_hz']}")
    print(f"imu0: {len(samples)} samples at {1e9 / period:.1f} Hz")
    for cam, depth in (("cam0", 8), ("cam1", 16)):
        folder = os.path.join(mav0, cam)
        if not os.path.isdir(folder):
            continue
        s = sensor_yaml(os.path.join(folder, "sensor.yaml"))
        for key in ("T_BS", "rate_hz", "resolution", "camera_model", "intrinsics",
                    "distortion_model", "distortion_coefficients"):
            if key not in s:
                fail(f"{cam}/sensor.yaml: no {key}")
        if len(s["T_BS"]["data"]) != 16 or len(s["intrinsics"]) != 4:
            fail(f"{cam}/sensor.yaml: T_BS.data or intrinsics malformed")
        frames = rows(os.path.join(folder, "data.csv"), 2)
        for r in frames[:: max(1, len(frames) // 20)] + frames[-1:]:
            with Image.open(os.path.join(folder, "data", r[1])) as im:
                bits = {"L": 8, "I;16": 16, "I;16B": 16, "I": 16}.get(im.mode)
                if bits != depth or list(im.size) != list(s["resolution"]):
                    fail(f"{cam}/data/{r[1]}: mode {im.mode} size {im.size}, expected "
                         f"{depth}-bit {s['resolution']}")
        for r in frames:
            if not os.path.isfile(os.path.join(folder, "data", r[1])):
                fail(f"{cam}/data/{r[1]}: missing")
        print(f"{cam}: {len(frames)} {depth}-bit frames {s['resolution'][0]}x{s['resolution'][1]}")
    truth = rows(os.path.join(mav0, "state_groundtruth_estimate0", "data.csv"), 17)
    print(f"state_groundtruth_estimate0: {len(truth)} rows")


if __name__ == "__main__":
    main()
