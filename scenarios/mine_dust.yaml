# The paper's subterranean experiment: a dark mine drift, lit only by the
# vehicle's LED, with heavy airborne dust stirred by the rotors.  The vehicle
# takes off and flies along the 50 m of pole markers.
name: mine_dust
seed: 1
world:
  environment: ../models/worlds/mine_drift.xml
  vehicle: ../models/vehicles/m100.yaml
  thermal_materials: ../models/materials/thermal.yaml
  start_position_m: [0.0, 0.0, 0.0]
sensors:
  rig: ../models/rigs/m100_vis_thermal.yaml
obscurants:
  dust: {enabled: true}
mission:
  cruise_speed_mps: 1.0
  ground_idle_s: 1.5           # static start: the filter initialises on the ground
  waypoints:
    - {position_m: [0.0, 0.0, 1.2], hold_s: 3.0}
    - {position_m: [10.0, 0.0, 1.2]}
    - {position_m: [20.0, 0.0, 1.2]}
    - {position_m: [30.0, 0.0, 1.2]}
    - {position_m: [40.0, 0.0, 1.2]}
    - {position_m: [50.0, 0.0, 1.2], hold_s: 2.0}
output:
  frames_every_s: 5.0
