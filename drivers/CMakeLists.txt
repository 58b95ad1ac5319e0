find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

# The hardware path: sources of sensor data other than the simulator.  Never
# MuJoCo or OpenGL: models, Eigen, OpenCV and yaml-cpp only.
murk_folder_library(NAME drivers
  SOURCES euroc_dataset.cc euroc_recorder.cc kalibr_yaml.cc recording.cc
  PUBLIC_DEPS murk_models
  PRIVATE_DEPS opencv_core opencv_imgcodecs yaml-cpp)
