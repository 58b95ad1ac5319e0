#!/usr/bin/env bash
# `murk calibrate` on bad input: exit code 2, exactly one line on stderr that
# says what is missing (naming the file, line or key), and no output folder.
#   calibrate_cli_test.sh MURK_BINARY DATA_DIR
set -u
murk="$1"; data="$2/euroc_calib_aprilgrid"
# The bad cases damage copies of the real AprilGrid set: without it, skipped.
[ -d "$data" ] || { echo "skipped: $data not found (set MURK_DATA_DIR)"; exit 77; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0

source "$(dirname "${BASH_SOURCE[0]}")/refusal_check.sh"

expect_bad() { # name, expected stderr substring, murk calibrate arguments (--out is added)
  local name="$1" want="$2"; shift 2
  "$murk" calibrate "$@" --out "$tmp/out_$name" >"$tmp/stdout" 2>"$tmp/stderr"
  check_refusal "$name" "$want" $? "$tmp/stderr" "$tmp/out_$name"
}

target="$data/target.yaml"
# Images without a target: grey PNGs written by Python's zlib (no imaging library needed).
mkdir -p "$tmp/blank/cam0"
/usr/bin/python3 - "$tmp/blank/cam0" <<'PY'
import struct, sys, zlib
w, h = 752, 480
raw = b"".join(b"\0" + bytes([128]) * w for _ in range(h))
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) + \
      chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
for i in range(10):
    open(f"{sys.argv[1]}/{i}.png", "wb").write(png)
PY
expect_bad no_detections "blank/cam0: the target of $target (aprilgrid 6x6, tag 0.088 m, spacing 0.3) found in none of the 10 images" \
  intrinsics "$tmp/blank" --camera cam0 --target "$target"
# Three views of the target.
mkdir -p "$tmp/few/cam0"; cp "$data"/cam0/{0,1,2}.jpg "$tmp/few/cam0/"
expect_bad too_few_views "few/cam0: too few views: the target found in 3 of 3 images, at least 8 needed" \
  intrinsics "$tmp/few" --camera cam0 --target "$target"
# Ten views of the board in one corner of the image: the edges are not seen.
mkdir -p "$tmp/corner/cam0"; for i in $(seq 0 9); do cp "$data/cam0/20.jpg" "$tmp/corner/cam0/$i.jpg"; done
expect_bad degenerate_coverage "corner/cam0: degenerate coverage: the target's corners reach 28 % of the image" \
  intrinsics "$tmp/corner" --camera cam0 --target "$target"
# One view that fills most of the image, ten times: nothing determines the focal length.
mkdir -p "$tmp/same/cam0"; for i in $(seq 0 9); do cp "$data/cam0/42.jpg" "$tmp/same/cam0/$i.jpg"; done
expect_bad degenerate_views "same/cam0: degenerate views: the 10 views show the target at 1 orientation(s)" \
  intrinsics "$tmp/same" --camera cam0 --target "$target"
# Target files with a missing key, a bad value, an unknown type.
printf "target_type: 'aprilgrid'\ntagCols: 6\ntagRows: 6\ntagSpacing: 0.3\n" > "$tmp/no_size.yaml"
expect_bad missing_key "no_size.yaml: tagSize: missing" intrinsics "$data" --camera cam0 --target "$tmp/no_size.yaml"
printf "target_type: 'aprilgrid'\ntagCols: 6\ntagRows: six\ntagSize: 0.088\ntagSpacing: 0.3\n" > "$tmp/bad_rows.yaml"
expect_bad bad_value "bad_rows.yaml:3: tagRows: expected a number, got 'six'" intrinsics "$data" --camera cam0 \
  --target "$tmp/bad_rows.yaml"
printf "target_type: 'circlegrid'\n" > "$tmp/circles.yaml"
expect_bad bad_type "circles.yaml:1: target_type: 'circlegrid': expected aprilgrid or checkerboard" \
  intrinsics "$data" --camera cam0 --target "$tmp/circles.yaml"
expect_bad no_target_file "$tmp/nowhere.yaml: cannot read the target file" intrinsics "$data" --camera cam0 \
  --target "$tmp/nowhere.yaml"
expect_bad no_camera "no folder cam5" intrinsics "$data" --camera cam5 --target "$target"
expect_bad no_dataset "$tmp/nowhere: no such dataset folder" intrinsics "$tmp/nowhere" --camera cam0 --target "$target"
# Stereo: the second camera sees nothing.
mkdir -p "$tmp/mono_pair/cam1"; cp -r "$data/cam0" "$tmp/mono_pair/cam0"; cp "$tmp"/blank/cam0/*.png "$tmp/mono_pair/cam1/"
expect_bad stereo_no_detections "mono_pair/cam1: the target of" stereo "$tmp/mono_pair" --cameras cam0,cam1 --target "$target"
# An existing output folder is not overwritten.
mkdir -p "$tmp/existing"
"$murk" calibrate intrinsics "$data" --camera cam0 --target "$target" --out "$tmp/existing" >/dev/null 2>"$tmp/stderr"
code=$?
if [ $code -eq 2 ] && [ "$(wc -l < "$tmp/stderr")" -eq 1 ] && grep -qF "already exists (not overwritten)" "$tmp/stderr" &&
   [ -z "$(ls -A "$tmp/existing")" ]; then
  passed=$((passed + 1)); echo "ok   existing_out: $(cat "$tmp/stderr")"
else
  failures=$((failures + 1)); echo "FAIL existing_out: exit $code"; cat "$tmp/stderr"
fi
# calibrate imu: an image folder has no IMU; the static EuRoC clip shows no
# target; intrinsics for other images, of a stereo calibration, or missing.
micro="$2/euroc_v1_01_micro"
expect_bad imu_not_euroc "not an EuRoC ASL dataset (no imu0/ folder)" imu "$data" --camera cam0 --target "$target"
expect_bad imu_no_detections "mav0/cam0: the target of $target (aprilgrid 6x6, tag 0.088 m, spacing 0.3) found in none of the" \
  imu "$micro" --camera cam0 --target "$target"
sed 's/^resolution: .*/resolution: [640, 480]/' "$micro/mav0/cam0/sensor.yaml" > "$tmp/cam0_640.yaml"
expect_bad imu_wrong_intrinsics "$tmp/cam0_640.yaml: for 640x480 images, those of $micro/mav0/cam0 are 752x480" \
  imu "$micro" --camera cam0 --target "$target" --intrinsics "$tmp/cam0_640.yaml"
echo '{"cameras": []}' > "$tmp/stereo.json"
expect_bad imu_stereo_intrinsics "$tmp/stereo.json: a stereo calibration: give one camera's sensor.yaml" \
  imu "$micro" --camera cam0 --target "$target" --intrinsics "$tmp/stereo.json"
expect_bad imu_missing_intrinsics "$tmp/none.json: cannot read" \
  imu "$micro" --camera cam0 --target "$target" --intrinsics "$tmp/none.json"
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
