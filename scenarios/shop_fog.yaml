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
  frames_every_s: 5.0
