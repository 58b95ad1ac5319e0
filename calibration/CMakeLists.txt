# Camera intrinsics, stereo and camera–IMU calibration and IMU noise
# statistics: AprilGrid detection with Debian's libapriltag, OpenCV's
# calibration as the start, one Ceres problem.  models, OpenCV, Ceres and
# libapriltag only: no simulator, no filter, no file formats of drivers/.
find_package(apriltag REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
murk_folder_library(NAME calibration
  SOURCES target.cc image_set.cc rig_calibration.cc opencv_calibration.cc imu_calibration.cc sensor_statistics.cc
  PUBLIC_DEPS murk_models Ceres::ceres opencv_core
  PRIVATE_DEPS apriltag::apriltag opencv_imgproc opencv_imgcodecs opencv_calib3d yaml-cpp)
