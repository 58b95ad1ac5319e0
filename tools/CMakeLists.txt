# The `murk` program.  tools/ may use everything below it.
set(view "${CMAKE_BINARY_DIR}/include_views/tools")
file(MAKE_DIRECTORY "${view}")
if(NOT EXISTS "${view}/tools")
  file(CREATE_LINK "${CMAKE_SOURCE_DIR}/tools" "${view}/tools" SYMBOLIC)
endif()
# tools/<script>.py under Debian's python3 (the run and calibration reports).
add_library(murk_python_script STATIC python_script.cc)
target_include_directories(murk_python_script PUBLIC "${view}")
target_compile_definitions(murk_python_script PRIVATE MURK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Camera calibration (murk calibrate): AprilGrid detection with Debian's
# libapriltag, OpenCV's calibration as the start, one Ceres problem.
find_package(apriltag REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(murk_calibrate STATIC calibrate/target.cc calibrate/image_set.cc calibrate/rig_calibration.cc
            calibrate/opencv_calibration.cc calibrate/imu_calibration.cc calibrate/calibrate_command.cc
            calibrate/imu_noise_command.cc)
target_include_directories(murk_calibrate PUBLIC "${view}")
target_link_libraries(murk_calibrate PUBLIC murk_models Ceres::ceres opencv_core
                      PRIVATE murk_drivers murk_fidelity murk_python_script apriltag::apriltag opencv_imgproc opencv_imgcodecs
                              opencv_calib3d nlohmann_json::nlohmann_json yaml-cpp)

# Sensor statistics (murk fidelity, murk calibrate imu-noise).
find_package(OpenCV 4 REQUIRED COMPONENTS video)
add_library(murk_fidelity STATIC fidelity/sensor_statistics.cc fidelity/fidelity_command.cc)
target_include_directories(murk_fidelity PUBLIC "${view}")
target_link_libraries(murk_fidelity PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE murk_drivers murk_models murk_python_script opencv_core opencv_imgproc opencv_video)

add_executable(murk murk_main.cc bench.cc eval_command.cc mask_command.cc render_command.cc)
target_include_directories(murk PRIVATE "${view}")
target_compile_definitions(murk PRIVATE MURK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(murk PRIVATE murk_scenarios murk_sim murk_calibrate murk_fidelity murk_python_script benchmark::benchmark
                      opencv_imgcodecs nlohmann_json::nlohmann_json)
