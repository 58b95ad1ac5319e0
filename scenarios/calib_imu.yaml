# Camera-IMU calibration in simulation: the vehicle shakes its cameras in
# front of the heated AprilGrid of calib_room.xml, 1.9-2.6 m away: quick
# side steps (roll), climbs and dives (pitch) and turns (yaw), so that the
# gyro sees rotation about every axis, changing fast enough to show the
# cameras' time offsets.  Both cameras at 20 Hz, lights on, no obscurants;
# flies on ground truth with the filter off.  Record it and calibrate
# (docs/calibration.md):
#   tools/murk run scenarios/calib_imu.yaml --record euroc --out RUN
#   tools/murk calibrate imu RUN/dataset --camera cam0 --target models/targets/aprilgrid_6x6.yaml
# The truth the calibration must find is the rig's (m100_vis_thermal.yaml),
# its time offsets written out here: the visible camera stamps its frames
# 2 ms late, the thermal camera 15 ms.
name: calib_imu
seed: 1
world:
  environment: ../models/worlds/calib_room.xml
  vehicle: ../models/vehicles/m100.yaml
  thermal_materials: ../models/materials/thermal.yaml
  start_position_m: [0.0, 0.0, 0.0]
sensors:
  rig: ../models/rigs/m100_vis_thermal.yaml
  visible: {rate_hz: 20, mount: {time_offset_s: 0.002}}
  thermal: {rate_hz: 20, mount: {time_offset_s: 0.015}}
control:
  state_source: groundtruth
  controller: pid
estimator:
  ekf: {enabled: false}
mission:
  cruise_speed_mps: 1.5
  cruise_yaw_rate_rad_s: 1.0
  waypoints:
    # The board's centre is at (3, 0, 1.5).
    - {position_m: [0.6, 0.0, 1.6], hold_s: 1.0}
    - {position_m: [0.6, 0.5, 1.6], yaw_offset_rad: -0.25}   # side steps: roll and yaw
    - {position_m: [0.6, -0.5, 1.6], yaw_offset_rad: 0.25}
    - {position_m: [0.6, 0.5, 1.6], yaw_offset_rad: -0.25}
    - {position_m: [0.6, -0.5, 1.6], yaw_offset_rad: 0.25}
    - {position_m: [0.6, 0.0, 2.0]}                           # climbs and dives, forward and back: pitch
    - {position_m: [1.1, 0.0, 1.3], yaw_offset_rad: 0.2}
    - {position_m: [0.4, 0.0, 1.9], yaw_offset_rad: -0.2}
    - {position_m: [1.1, 0.0, 1.3], yaw_offset_rad: 0.2}
    - {position_m: [0.4, 0.3, 1.9], yaw_offset_rad: -0.2}
    - {position_m: [0.9, -0.4, 1.4], yaw_offset_rad: 0.3}     # diagonals: all three together
    - {position_m: [0.5, 0.4, 1.8], yaw_offset_rad: -0.3}
    - {position_m: [0.9, -0.4, 1.4], yaw_offset_rad: 0.3}
    - {position_m: [0.6, 0.4, 1.4], yaw_offset_rad: -0.3}     # and once more, mirrored
    - {position_m: [0.6, -0.4, 1.9], yaw_offset_rad: 0.3}
    - {position_m: [1.1, 0.3, 1.3], yaw_offset_rad: -0.2}
    - {position_m: [0.4, -0.3, 1.9], yaw_offset_rad: 0.2}
    - {position_m: [1.1, 0.0, 1.3]}
    - {position_m: [0.6, 0.5, 1.8], yaw_offset_rad: -0.25}
    - {position_m: [0.6, -0.5, 1.4], yaw_offset_rad: 0.25}
    - {position_m: [0.6, 0.5, 1.8], yaw_offset_rad: -0.25}
    - {position_m: [0.6, -0.5, 1.4], yaw_offset_rad: 0.25}
    - {position_m: [0.6, 0.0, 1.6], hold_s: 1.0}
output:
  frames_every_s: 5.0
  video: false
