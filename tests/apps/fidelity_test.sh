#!/usr/bin/env bash
# murk fidelity and murk calibrate imu-noise against real data and closed
# forms:
# - an IMU-only murk flight with the EuRoC preset
#   (models/imus/euroc_firefly_adis16448.yaml) has each in-flight band's
#   `all` rms (5–20, 20–50, 50–100 Hz, accel and gyro) within a factor of
#   2 of the real EuRoC V1_01 flight's; with the M100 defaults none is 10×
#   below;
# - every band rms in fidelity.json agrees within 1 % with scipy.signal's
#   Welch PSD (an independent reader of the same CSVs);
# - calibrate imu-noise on a minute at rest recovers the simulated
#   white-noise densities within 10 %;
# - bad spans exit 2 with one line and leave no folder.
# The EuRoC comparisons are skipped, and say so, without MURK_DATA_DIR.
#   fidelity_test.sh MURK_BINARY SOURCE_DIR DATA_DIR
set -u
murk="$1"; src="$2"; data="$3/euroc_v1_01_micro"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

"$murk" run "$src/scenarios/imu_hover.yaml" --set-file "$src/models/imus/euroc_firefly_adis16448.yaml" \
  --record euroc --out "$tmp/euroc_preset" >/dev/null 2>"$tmp/err" || fail "the preset flight: $(tail -1 "$tmp/err")"
"$murk" run "$src/scenarios/imu_hover.yaml" --set sensors.imu_vibration.enabled=true \
  --record euroc --out "$tmp/m100" >/dev/null 2>"$tmp/err" || fail "the M100 flight: $(tail -1 "$tmp/err")"

# The white noise of a minute standing on the ground (no vibration).
"$murk" run "$src/scenarios/imu_hover.yaml" --set duration_s=60 --set mission.ground_idle_s=60 \
  --record euroc --out "$tmp/static" >/dev/null 2>"$tmp/err" || fail "the static recording: $(tail -1 "$tmp/err")"
if "$murk" calibrate imu-noise "$tmp/static/dataset" --out "$tmp/noise" >"$tmp/out" 2>&1; then
  /usr/bin/python3 - "$tmp/noise/imu.yaml" "$tmp/static/config.yaml" <<'PY' || fail "imu-noise: densities off"
import sys, yaml
got = yaml.safe_load(open(sys.argv[1]))
imu = yaml.safe_load(open(sys.argv[2]))["sensors"]["imu"]
ok = True
for k, c in (("gyroscope_noise_density", "gyro_noise_density_rad_s_rthz"),
             ("accelerometer_noise_density", "accel_noise_density_m_s2_rthz")):
    r = got[k] / imu[c]
    print(f"imu-noise {k}: {got[k]:.4g} against the simulated {imu[c]:.4g} ({r:.3f})")
    ok &= abs(r - 1) < 0.1
sys.exit(0 if ok else 1)
PY
else
  fail "calibrate imu-noise: $(tail -1 "$tmp/out")"
fi

# Bad input: one line, exit 2, nothing written.
"$murk" fidelity "$tmp/m100/dataset" "$tmp/m100/dataset" --span-a 5:3 --out "$tmp/bad" >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && [ ! -e "$tmp/bad" ] || fail "a reversed span: $(cat "$tmp/err")"
"$murk" fidelity "$tmp/m100/dataset" "$tmp/m100/dataset" --span-b 500:600 --out "$tmp/bad" >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q -- "--span-b 500" "$tmp/err" && [ ! -e "$tmp/bad" ] || fail "an empty span: $(cat "$tmp/err")"

if [ ! -d "$data" ]; then
  echo "skipped the EuRoC comparison: $data not found (set MURK_DATA_DIR)"
else
  for preset in euroc_preset m100; do
    "$murk" fidelity "$data" "$tmp/$preset/dataset" --span-a 20:140 --span-b 35:85 --out "$tmp/fid_$preset" \
      >"$tmp/fid_$preset.txt" 2>&1 || { fail "fidelity $preset: $(tail -1 "$tmp/fid_$preset.txt")"; continue; }
    [ -s "$tmp/fid_$preset/fidelity.png" ] && [ -s "$tmp/fid_$preset/report.html" ] || fail "$preset: no report"
  done
  /usr/bin/python3 - "$tmp" "$data" <<'PY' || fail "the band figures"
import json, sys
import numpy as np
from scipy.signal import welch
tmp, data = sys.argv[1], sys.argv[2]
ok = True
def load(path, t0, t1):
    d = np.loadtxt(path + "/mav0/imu0/data.csv", delimiter=",", comments="#")
    t = (d[:, 0] - d[0, 0]) * 1e-9
    return d[(t >= t0) & (t < t1)]
for preset, floor, ceil in (("euroc_preset", 0.5, 2.0), ("m100", 0.1, 10.0)):
    j = json.load(open(f"{tmp}/fid_{preset}/fidelity.json"))
    sets = {"a": load(data, 20, 140), "b": load(f"{tmp}/{preset}/dataset", 35, 85)}
    for band in j["imu"]["bands"]:
        # scipy's Welch, the same windows, on the same samples.
        for k in ("a", "b"):
            cols = [1, 2, 3] if band["sensor"] == "gyro" else [4, 5, 6]
            f, p = welch(sets[k][:, cols], fs=200.0, window="hann", nperseg=256, axis=0)
            sel = (f >= band["lo_hz"]) & ((f < band["hi_hz"]) | ((band["hi_hz"] >= 100) & (f <= band["hi_hz"])))
            rms = np.sqrt(p[sel].sum(0) * (f[1] - f[0]))
            want = np.sqrt((rms ** 2).sum()) if band["axis"] == "all" else rms["xyz".index(band["axis"])]
            if abs(band["rms_" + k] / want - 1) > 0.01:
                print(f"{preset} {band['sensor']} {band['axis']} {band['lo_hz']}-{band['hi_hz']} {k}: {band['rms_' + k]:.5g} against scipy {want:.5g}")
                ok = False
        if band["axis"] == "all" and band["lo_hz"] >= 5:
            print(f"{preset} {band['sensor']:5s} {band['lo_hz']:3g}-{band['hi_hz']:3g} Hz: real {band['rms_a']:.4g}, murk {band['rms_b']:.4g}, ratio {band['ratio']:.3f}")
            ok &= floor <= band["ratio"] <= ceil
sys.exit(0 if ok else 1)
PY
fi
echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
