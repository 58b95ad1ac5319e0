murk_folder_library(NAME models
  SOURCES camera_calibration.cc camera_model.cc config.cc occupancy_grid.cc output_folder.cc thermal_agc.cc vehicle_spec.cc
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp Threads::Threads)
