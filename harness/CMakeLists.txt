murk_folder_library(NAME harness
  SOURCES estimator_files.cc estimator_run.cc estimator_score.cc flight_loop.cc identify.cc landmark_truth.cc mission_planning.cc replay.cc runner.cc
          scenario.cc seed_batch.cc trajectory_file.cc trajectory_metrics.cc
  PUBLIC_DEPS murk_models murk_sim murk_estimator murk_controller murk_drivers nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgcodecs opencv_videoio)
