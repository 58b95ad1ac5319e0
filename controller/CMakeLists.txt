murk_folder_library(NAME controller
  SOURCES attitude_controller.cc attitude_identification.cc box_qp.cc figure8_trajectory.cc
          linear_mpc.cc min_snap_trajectory.cc mixer.cc grid_path.cc path_planner.cc
          guidance.cc position_pid.cc safety_monitor.cc trajectory.cc waypoint_trajectory.cc
  PUBLIC_DEPS murk_models
  PRIVATE_DEPS murk_ompl)
