include(GoogleTest)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

# murk_test(<folder>/<name>_test.cc LIBS ...): one GoogleTest binary per file.
function(murk_test source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  get_filename_component(name "${source}" NAME_WE)
  get_filename_component(folder "${source}" DIRECTORY)
  set(target "${folder}_${name}")
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/..")
  target_compile_definitions(${target} PRIVATE MURK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()

murk_test(models/config_test.cc LIBS murk_models)
murk_test(models/geometry_test.cc LIBS murk_models)
murk_test(models/quantile_test.cc LIBS murk_models)
murk_test(sim/imu_model_test.cc LIBS murk_sim murk_calibration)
murk_test(sim/world_test.cc LIBS murk_sim)
murk_test(sim/image_motion_test.cc LIBS murk_sim)
murk_test(sim/occupancy_builder_test.cc LIBS murk_sim mujoco::mujoco)
murk_test(controller/box_qp_test.cc LIBS murk_controller Ceres::ceres)
murk_test(controller/figure8_trajectory_test.cc LIBS murk_controller)
murk_test(controller/guidance_test.cc LIBS murk_controller)
murk_test(controller/linear_mpc_test.cc LIBS murk_controller)
murk_test(controller/min_snap_trajectory_test.cc LIBS murk_controller)
murk_test(controller/mixer_test.cc LIBS murk_controller)
murk_test(controller/occupancy_grid_test.cc LIBS murk_controller)
murk_test(controller/path_planner_test.cc LIBS murk_controller)
murk_test(controller/safety_monitor_test.cc LIBS murk_controller)
murk_test(controller/waypoint_trajectory_test.cc LIBS murk_controller)
murk_test(controller/attitude_controller_test.cc LIBS murk_controller murk_sim)
murk_test(harness/scenario_test.cc LIBS murk_harness)
murk_test(harness/runner_test.cc LIBS murk_harness opencv_videoio)
murk_test(harness/video_file_test.cc LIBS murk_harness opencv_videoio opencv_imgproc)
murk_test(harness/sensor_realism_test.cc LIBS murk_harness)
murk_test(harness/identify_test.cc LIBS murk_harness)
murk_test(harness/landmark_truth_test.cc LIBS murk_harness)
murk_test(harness/figure8_test.cc LIBS murk_harness)
murk_test(harness/shop_plan_test.cc LIBS murk_harness)

# The murk program end to end: exit codes, one-line errors, run folders.
add_test(NAME apps.cli COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}")
# tools/report.py on a synthetic run folder (Debian's /usr/bin/python3).
add_test(NAME tools.report COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/tools/report_test.sh" "${CMAKE_SOURCE_DIR}")
# murk trials and murk eval end to end on short flights; the statistics
# against published examples (tools/trials.py on scipy.stats).
add_test(NAME apps.trials COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/trials_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}")
# murk sweep and murk tune (tools/sweep.py, tune.py, engines.py) on short
# flights: on local processes, and on a Dask scheduler with two workers on
# 127.0.0.1 that the test starts and stops.
foreach(t sweep tune dask)
  add_test(NAME apps.${t} COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/${t}_test.sh"
           $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}")
endforeach()
# murk run --record, then murk replay: the flight's estimate again, and an
# EuRoC recording an independent reader opens (the bag format when this
# build has ROS1).
set(murk_record_formats euroc)
if(MURK_HAVE_ROS1)
  list(APPEND murk_record_formats bag)
endif()
add_test(NAME apps.record COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/record_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}" ${murk_record_formats})
add_test(NAME tools.trials_statistics COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/tools/trials_stats_test.py"
         "${CMAKE_SOURCE_DIR}")
murk_test(sim/renderer_test.cc LIBS murk_sim mujoco::mujoco opencv_imgcodecs)
murk_test(sim/render_geometry_test.cc LIBS murk_sim opencv_imgproc)
murk_test(sim/visible_camera_test.cc LIBS murk_sim)
murk_test(sim/thermal_camera_test.cc LIBS murk_sim)
murk_test(sim/surface_detail_test.cc LIBS murk_sim)
murk_test(sim/obscurants_test.cc LIBS murk_sim)
murk_test(sim/procedural_noise_test.cc LIBS murk_sim)
murk_test(estimator/entropy_mask_test.cc LIBS murk_estimator)
murk_test(estimator/feature_candidates_test.cc LIBS murk_estimator)
murk_test(models/camera_model_test.cc LIBS murk_models)
murk_test(models/thermal_agc_test.cc LIBS murk_models)
murk_test(models/serial_worker_test.cc LIBS murk_models)
murk_test(estimator/propagation_test.cc LIBS murk_estimator)
murk_test(estimator/patch_test.cc LIBS murk_estimator)
murk_test(estimator/photometric_update_test.cc LIBS murk_estimator)
murk_test(estimator/ekf_test.cc LIBS murk_estimator)
murk_test(estimator/zero_velocity_test.cc LIBS murk_estimator)
murk_test(estimator/state_helper_test.cc LIBS murk_estimator)
murk_test(estimator/initialization_test.cc LIBS murk_estimator)
murk_test(harness/estimator_test.cc LIBS murk_harness)
murk_test(harness/closed_loop_test.cc LIBS murk_harness)
murk_test(harness/estimate_feed_test.cc LIBS murk_harness)
murk_test(harness/seed_batch_test.cc LIBS murk_harness)
murk_test(harness/trajectory_metrics_test.cc LIBS murk_harness)
murk_test(drivers/euroc_dataset_test.cc LIBS murk_drivers opencv_imgcodecs)
murk_test(estimator/reorder_buffer_test.cc LIBS murk_estimator)
murk_test(estimator/filter_session_test.cc LIBS murk_estimator)
murk_test(harness/replay_test.cc LIBS murk_harness)
# Real datasets (EuRoC, the RealSense walk) live outside the repository:
# in MURK_DATA_DIR (-DMURK_DATA_DIR=, or the environment's at configure
# time, which wins over the cache), else ../shared/data beside the
# checkout.  Without them the real-data tests report themselves skipped.
set(MURK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real datasets for the tests (euroc_v1_01_micro, …)")
if(DEFINED ENV{MURK_DATA_DIR})
  set(MURK_DATA_DIR "$ENV{MURK_DATA_DIR}" CACHE PATH "real datasets for the tests (euroc_v1_01_micro, …)" FORCE)
endif()
if(NOT IS_DIRECTORY "${MURK_DATA_DIR}/euroc_v1_01_micro")
  message(STATUS "murk: no real datasets in ${MURK_DATA_DIR}: the real-data tests will be skipped (set MURK_DATA_DIR)")
endif()
target_compile_definitions(harness_replay_test PRIVATE MURK_DATA_DIR="${MURK_DATA_DIR}")
add_test(NAME apps.replay_report COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/replay_report_test.sh"
         $<TARGET_FILE:murk> "${MURK_DATA_DIR}")
add_test(NAME apps.vibration_replay COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/vibration_replay_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}" "${MURK_DATA_DIR}")
# Without the data these say so and exit 77: ctest reports them skipped.
set_tests_properties(apps.replay_report apps.vibration_replay PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME apps.fidelity COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/fidelity_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}" "${MURK_DATA_DIR}")
# Camera calibration (calibration/, apps/cli/calibrate_command): models, target files and synthetic
# calibrations; the real EuRoC calibration images against the published
# calibration; and the command on bad input (exit 2, one line, no folder).
murk_test(calibration/calibrate_test.cc LIBS murk_calibration murk_models opencv_calib3d opencv_imgcodecs)
murk_test(calibration/imu_calibration_test.cc LIBS murk_calibration murk_models)
murk_test(calibration/calibrate_real_test.cc LIBS murk_cli_commands murk_calibration murk_drivers nlohmann_json::nlohmann_json)
murk_test(calibration/sensor_statistics_test.cc LIBS murk_calibration)
target_compile_definitions(calibration_calibrate_real_test PRIVATE MURK_DATA_DIR="${MURK_DATA_DIR}")
add_test(NAME apps.calibrate_cli COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/calibrate_cli_test.sh"
         $<TARGET_FILE:murk> "${MURK_DATA_DIR}")
set_tests_properties(apps.calibrate_cli PROPERTIES SKIP_RETURN_CODE 77)
# The heated AprilGrid in simulation (scenarios/calib_target.yaml): both
# cameras' rendered images of it show most tags to the detector; and
# calibrate stereo and imu on recordings of it find the truth.
murk_test(calibration/calib_target_test.cc LIBS murk_harness murk_sim murk_calibration)
add_test(NAME apps.calibrate_sim COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/calibrate_sim_test.sh"
         $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}")
# ROS1 (CI installs it; drivers/CMakeLists.txt finds it): bags and the node.
if(MURK_HAVE_ROS1)
  murk_test(drivers/rosbag_test.cc LIBS murk_drivers murk_ros1)
  add_executable(euroc_to_bag drivers/euroc_to_bag.cc)
  target_link_libraries(euroc_to_bag PRIVATE murk_drivers)
  # roscore, murk_ros, rosbag play and record on 127.0.0.1: the node's
  # odometry against the ground truth of the real EuRoC clip and of a bag
  # recorded from a short simulated flight.  The bag plays in real time, so
  # these run alone (RUN_SERIAL): beside apps.calibrate_sim's two busy
  # cores the node fell behind the sim bag and ended 0.35 m off (0.016 m
  # alone).
  add_test(NAME apps.field_binary COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/field_binary_test.sh"
           $<TARGET_FILE:murk_ros>)
  foreach(bag euroc sim)
    add_test(NAME apps.ros_node_${bag} COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/apps/ros_node_test.sh" ${bag}
             $<TARGET_FILE:murk_ros> $<TARGET_FILE:euroc_to_bag> $<TARGET_FILE:murk> "${CMAKE_SOURCE_DIR}"
             "${MURK_DATA_DIR}")
    set_tests_properties(apps.ros_node_${bag} PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  endforeach()
endif()
