# The paper's indoor experiment: a machine shop filled with fog, with the
# lights off in its east half and no on-board light.  The vehicle takes off
# in the lit half and flies down the aisle into the dark half.
name: shop_fog
seed: 1
world:
  environment: ../models/worlds/machine_shop.xml
  vehicle: ../models/vehicles/m100.yaml
  thermal_materials: ../models/materials/thermal.yaml
  start_position_m: [3.0, 0.0, 0.0]
sensors:
  rig: ../models/rigs/m100_vis_thermal.yaml
  imu_vibration: {enabled: true}   # the rotors shake the IMU (docs/sensors.md)
  # The filter's calibration is a Kalibr calibration of the rig, not the
  # truth: about 0.5 deg and 5 mm of extrinsic error, 0.5 % focal length,
  # 1 px principal point, and no knowledge of the cameras' stamping delays
  # (the rig's true time offsets: visible 2 ms, thermal 15 ms late).
  calibration_error:
    visible: {rotation_rpy_rad: [0.005, -0.005, 0.004], position_m: [0.003, -0.003, 0.002],
              focal_fraction: 0.005, cx_px: 0.7, cy_px: -0.7, time_offset_s: -0.002}
    thermal: {rotation_rpy_rad: [-0.004, 0.005, -0.005], position_m: [-0.003, 0.002, 0.003],
              focal_fraction: -0.005, cx_px: -0.7, cy_px: 0.7, time_offset_s: -0.015}
control:
  state_source: estimate       # closed loop: the MPC flies on the filter's estimate
obscurants:
  fog: {enabled: true, visibility_m: 20.0, lwir_ratio: 0.02, density_variation: 0.5}
events:
  - {time_s: 0.0, lights_off: dark_}
  - {time_s: 0.0, lights_off: led}
mission:
  cruise_speed_mps: 0.8
  ground_idle_s: 1.5           # static start: the filter initialises on the ground
  waypoints:
    - {position_m: [3.0, 0.0, 1.5], hold_s: 3.0}
    - {position_m: [11.0, 0.0, 1.5], hold_s: 1.0}
    - {position_m: [20.0, 0.0, 1.5], hold_s: 2.0}
output:
  frames_every_s: 8.0           # 8 sample frames per camera, the report's rows
