find_package(PkgConfig REQUIRED)
# video.mp4 (video_file.cc): FFmpeg's muxer, encoders and scaler.
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)

murk_folder_library(NAME harness
  SOURCES estimator_files.cc estimator_run.cc estimator_score.cc flight_loop.cc identify.cc landmark_truth.cc mission_planning.cc replay.cc runner.cc
          scenario.cc seed_batch.cc trajectory_file.cc trajectory_metrics.cc video_file.cc
  PUBLIC_DEPS murk_models murk_sim murk_estimator murk_controller murk_drivers nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgcodecs PkgConfig::FFMPEG)
