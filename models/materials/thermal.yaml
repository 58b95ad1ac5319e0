# Temperature and emissivity of the materials of models/worlds/*.xml in the
# LWIR band (8-14 um).  Sources and reasoning: docs/sensors.md.
air_temperature_c: 18.0
default_material: {name: default, temperature_c: 18.0, emissivity: 0.9, texture_amplitude_K: 0.3, texture_scale_m: 0.5}
materials:
  # Machine shop (indoor, about 20 C)
  - {name: concrete, temperature_c: 17.0, emissivity: 0.92, texture_amplitude_K: 0.4, texture_scale_m: 1.5, detail_amplitude_K: 0.25, detail_scale_m: 0.12}
  - {name: wall_paint, temperature_c: 19.0, emissivity: 0.93, texture_amplitude_K: 0.3, texture_scale_m: 2.0, detail_amplitude_K: 0.15, detail_scale_m: 0.15}
  - {name: steel_machine, temperature_c: 21.0, emissivity: 0.35, texture_amplitude_K: 0.5, texture_scale_m: 0.4, detail_amplitude_K: 0.3, detail_scale_m: 0.1}
  - {name: machine_running, temperature_c: 42.0, emissivity: 0.85, texture_amplitude_K: 3.0, texture_scale_m: 0.3, detail_amplitude_K: 1, detail_scale_m: 0.1}
  - {name: wood, temperature_c: 19.5, emissivity: 0.9, texture_amplitude_K: 0.3, texture_scale_m: 0.3, detail_amplitude_K: 0.3, detail_scale_m: 0.05}
  - {name: cardboard, temperature_c: 19.0, emissivity: 0.9, texture_amplitude_K: 0.2, texture_scale_m: 0.3, detail_amplitude_K: 0.2, detail_scale_m: 0.08}
  - {name: shelf_metal, temperature_c: 19.5, emissivity: 0.3, texture_amplitude_K: 0.2, texture_scale_m: 0.5, detail_amplitude_K: 0.2, detail_scale_m: 0.1}
  - {name: pipe_warm, temperature_c: 48.0, emissivity: 0.9, texture_amplitude_K: 1.5, texture_scale_m: 0.8, detail_amplitude_K: 0.5, detail_scale_m: 0.1}
  - {name: radiator, temperature_c: 55.0, emissivity: 0.92, texture_amplitude_K: 2.0, texture_scale_m: 0.3, detail_amplitude_K: 0.8, detail_scale_m: 0.05}
  # Mine drift (rock near ambient, weak gradients)
  - {name: rock, temperature_c: 14.0, emissivity: 0.93, texture_amplitude_K: 0.6, texture_scale_m: 0.7}
  - {name: rock_floor, temperature_c: 13.5, emissivity: 0.94, texture_amplitude_K: 0.5, texture_scale_m: 0.6}
  - {name: wet_rock, temperature_c: 11.5, emissivity: 0.96, texture_amplitude_K: 0.3, texture_scale_m: 0.5}
  - {name: timber, temperature_c: 14.5, emissivity: 0.9, texture_amplitude_K: 0.3, texture_scale_m: 0.3}
  - {name: rail_steel, temperature_c: 13.0, emissivity: 0.3, texture_amplitude_K: 0.2, texture_scale_m: 1.0}
  - {name: marker_pole, temperature_c: 14.0, emissivity: 0.9, texture_amplitude_K: 0.2, texture_scale_m: 0.5}
  - {name: marker_tape, temperature_c: 14.0, emissivity: 0.5, texture_amplitude_K: 0.1, texture_scale_m: 0.5}
  # The heated calibration target of calib_room.xml: a warmed plate whose
  # black pattern is 20 K warmer than its white face (a heated board, the
  # usual practice for LWIR calibration; docs/calibration.md), with little
  # texture so the pattern's edges dominate.
  - {name: target_black, temperature_c: 45.0, emissivity: 0.95, texture_amplitude_K: 0.1, texture_scale_m: 0.5}
  - {name: target_white, temperature_c: 25.0, emissivity: 0.95, texture_amplitude_K: 0.1, texture_scale_m: 0.5}
