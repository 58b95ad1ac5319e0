# Camera calibration in simulation: the vehicle waves its cameras in front
# of the heated AprilGrid of calib_room.xml (models/targets/aprilgrid_6x6.yaml,
# its black squares 20 K warmer than the white), from 1.4 to 3 m, turned by
# up to ±0.45 rad so that the board, leaning back 25°, is seen at varied
# angles and in every part of both images.  Lights on, no obscurants; flies
# on ground truth with the filter off.  Record it and calibrate
# (docs/calibration.md):
#   tools/murk run scenarios/calib_target.yaml --record euroc --out RUN
#   tools/murk calibrate intrinsics RUN/dataset --camera cam1 --target models/targets/aprilgrid_6x6.yaml
# The cameras run at 2 Hz: about 110 views each, what a calibration wants
# (Kalibr's users subsample a bag to a few Hz the same way).
name: calib_target
seed: 1
world:
  environment: ../models/worlds/calib_room.xml
  vehicle: ../models/vehicles/m100.yaml
  thermal_materials: ../models/materials/thermal.yaml
  start_position_m: [0.0, 0.0, 0.0]
sensors:
  rig: ../models/rigs/m100_vis_thermal.yaml
  visible: {rate_hz: 2}
  thermal: {rate_hz: 2}
control:
  state_source: groundtruth
  controller: pid
estimator:
  ekf: {enabled: false}
mission:
  cruise_speed_mps: 0.8
  cruise_yaw_rate_rad_s: 0.3
  waypoints:
    # The board's centre is at (3, 0, 1.5); B flies 1.4-3 m in front of it.
    - {position_m: [1.0, 0.0, 1.7], hold_s: 1.0}
    - {position_m: [1.0, 0.0, 1.7], hold_s: 1.0, yaw_offset_rad: 0.3}    # board in the image's right half
    - {position_m: [1.0, 0.0, 1.7], hold_s: 1.0, yaw_offset_rad: -0.3}   # and in its left half
    - {position_m: [1.0, 0.9, 1.9], hold_s: 1.0, yaw_offset_rad: -0.42}  # from the left
    - {position_m: [1.0, -0.9, 1.5], hold_s: 1.0, yaw_offset_rad: 0.42}  # from the right
    - {position_m: [1.6, 0.0, 1.6], hold_s: 1.0}                         # close: the board fills the images
    - {position_m: [1.6, 0.4, 2.0], hold_s: 1.0, yaw_offset_rad: 0.1}
    - {position_m: [1.6, -0.4, 1.2], hold_s: 1.0, yaw_offset_rad: -0.1}
    - {position_m: [0.0, 1.0, 2.1], hold_s: 1.0, yaw_offset_rad: -0.45}  # far, from the left
    - {position_m: [0.0, -1.0, 1.5], hold_s: 1.0, yaw_offset_rad: 0.45}  # far, from the right
    - {position_m: [0.3, 0.0, 1.8], hold_s: 1.0}
output:
  frames_every_s: 5.0
  video: false
