#!/usr/bin/env bash
# The filter through a real vehicle's vibration: a short half-resolution
# mine_dust flight recorded without vibration, the EuRoC V1_01 flight's IMU
# above 20 Hz added to it (add_vibration.py: the band of the rotors'
# harmonics and their aliases, 1.35 m/s² and 0.044 rad/s rms at 50–100 Hz),
# replayed with the same filter and the same believed VN-100 noise: no
# reset, and the ATE within 2x of the clean recording's plus 0.1 m (this
# 25 s flight's clean ATE is a few centimetres, so a ratio alone swings:
# 0.133 against 0.026 m; the full mine_dust flight: 1.07x, and 1.5x with
# everything above 5 Hz, docs/experiments.md; everything above 5 Hz on this
# short flight, 0.349 m, fails).  Skipped, and says so, without
# MURK_DATA_DIR's EuRoC clip.
#   vibration_replay_test.sh MURK_BINARY SOURCE_DIR DATA_DIR
set -u
murk="$1"; src="$2"; euroc="$3/euroc_v1_01_micro"
[ -d "$euroc" ] || { echo "skipped: $euroc not found (set MURK_DATA_DIR)"; exit 77; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$murk" run "$src/scenarios/mine_dust.yaml" --set-file "$src/tests/data/half_resolution.yaml" --set duration_s=25 \
  --set output.video=false --set output.frames_every_s=0 --set sensors.imu_vibration.enabled=false --seed 2 \
  --record euroc --out "$tmp/flight" >"$tmp/log" 2>&1 || { tail -3 "$tmp/log"; exit 1; }
/usr/bin/python3 "$src/tests/apps/add_vibration.py" "$euroc" "$tmp/flight/dataset" "$tmp/shaken" 20 || exit 1
"$murk" replay "$tmp/flight/dataset" --out "$tmp/clean" >"$tmp/clean.log" 2>&1 || { tail -3 "$tmp/clean.log"; exit 1; }
"$murk" replay "$tmp/shaken" --out "$tmp/shaken_replay" >"$tmp/shaken.log" 2>&1 || { tail -3 "$tmp/shaken.log"; exit 1; }
/usr/bin/python3 - "$tmp/clean/metrics.json" "$tmp/shaken_replay/metrics.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
print(f"clean: ATE {a['ate_rmse_m']:.3f} m, final {a['final_position_error_m']:.3f} m, resets {a['resets']}")
print(f"with EuRoC's vibration above 20 Hz: ATE {b['ate_rmse_m']:.3f} m, final {b['final_position_error_m']:.3f} m, resets {b['resets']}")
ok = b["resets"] == 0 and not b["diverged"] and b["ate_rmse_m"] <= 2 * a["ate_rmse_m"] + 0.1
print(f"{int(ok)} passed, {int(not ok)} failed")
sys.exit(0 if ok else 1)
PY
