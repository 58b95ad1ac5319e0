# The suite's short flights fly both cameras at half resolution (a quarter
# of the pixels: the same scene, the same lenses, four times cheaper):
# `--set-file tests/data/half_resolution.yaml`, or HalfResolutionCameras()
# (tests/harness/half_resolution.h) in C++.
sensors.visible.intrinsics: {width: 322, height: 241, fx: 227.5, fy: 227.5, cx: 160.75, cy: 120.25, k1: -0.08, k2: 0.02, p1: 0.0, p2: 0.0}
sensors.thermal.intrinsics: {width: 320, height: 256, fx: 382.5, fy: 382.5, cx: 159.75, cy: 127.75, k1: -0.05, k2: 0.0, p1: 0.0, p2: 0.0}
