# The applications: the `murk` program (apps/cli/) and the ROS1 node
# (apps/ros/).  Each is a thin layer over the folder libraries; headers are
# included as "apps/<app>/<name>.h".  Both binaries go to <build>/bin.
set(view "${CMAKE_BINARY_DIR}/include_views/apps")
file(MAKE_DIRECTORY "${view}")
if(NOT EXISTS "${view}/apps")
  file(CREATE_LINK "${CMAKE_SOURCE_DIR}/apps" "${view}/apps" SYMBOLIC)
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video)

# tools/<script>.py under Debian's python3 (the run, calibration and
# fidelity reports).
add_library(murk_python_script STATIC cli/python_script.cc)
target_include_directories(murk_python_script PUBLIC "${view}")
target_compile_definitions(murk_python_script PRIVATE MURK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The commands the calibration and fidelity tests drive without the whole
# program: murk calibrate, murk calibrate imu-noise, murk fidelity.
add_library(murk_cli_commands STATIC cli/calibrate_command.cc cli/imu_noise_command.cc cli/fidelity_command.cc)
target_include_directories(murk_cli_commands PUBLIC "${view}")
target_link_libraries(murk_cli_commands PUBLIC murk_calibration
                      PRIVATE murk_drivers murk_models murk_python_script opencv_imgproc opencv_imgcodecs opencv_video
                              nlohmann_json::nlohmann_json yaml-cpp)

add_executable(murk cli/murk_main.cc cli/bench.cc cli/eval_command.cc cli/mask_command.cc cli/render_command.cc)
target_include_directories(murk PRIVATE "${view}")
target_compile_definitions(murk PRIVATE MURK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(murk PRIVATE murk_harness murk_sim murk_calibration murk_cli_commands murk_python_script
                      benchmark::benchmark opencv_imgcodecs nlohmann_json::nlohmann_json)
set_target_properties(murk PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

if(MURK_HAVE_ROS1)
  # The ROS1 node: the filter, the safety monitor and the MPC on live
  # topics.  Never the simulator: a field computer's binary.
  add_executable(murk_ros ros/ros_node.cc)
  target_link_libraries(murk_ros PRIVATE murk_drivers murk_estimator murk_controller murk_ros1)
  set_target_properties(murk_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
endif()
