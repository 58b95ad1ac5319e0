find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

# ROS1 (Debian's ros_comm 1.15), optional: with it murk reads and writes
# bags and apps/ros builds the murk_ros node.  rosbag's CMake config loads pluginlib
# (a ROS 2 package in Debian), whose ament hooks run Python 3 and need
# Debian's ament_package: point them at /usr/bin/python3, not whatever
# python3 comes first on PATH.  Debian's rosbag.pc is broken (it requires
# the ROS 2 pluginlib), hence the CMake configs.  The messages are headers
# only, so only their headers are looked for: some message configs
# (nav_msgs, tf2_msgs) would pull in catkin, and with it BUILD_SHARED_LIBS
# and catkin's test targets.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 for ROS's CMake hooks (Debian's ament_package)")
find_package(roscpp QUIET)
find_package(rosbag QUIET)
set(murk_ros1_headers)
foreach(header sensor_msgs/Imu.h sensor_msgs/Joy.h nav_msgs/Odometry.h geometry_msgs/PoseStamped.h
               diagnostic_msgs/DiagnosticArray.h tf2_msgs/TFMessage.h)
  string(MAKE_C_IDENTIFIER "MURK_HEADER_${header}" var)
  find_path(${var} ${header})
  list(APPEND murk_ros1_headers ${var})
endforeach()
set(murk_ros1_found ${roscpp_FOUND})
foreach(var rosbag_FOUND ${murk_ros1_headers})
  if(NOT ${var})
    set(murk_ros1_found OFF)
  endif()
endforeach()
if(murk_ros1_found)
  set(MURK_HAVE_ROS1 ON CACHE INTERNAL "ROS1 found: bags and the murk_ros node are built")
  message(STATUS "murk: ROS1 found: bags and murk_ros are built")
  add_library(murk_ros1 INTERFACE)
  target_include_directories(murk_ros1 SYSTEM INTERFACE ${roscpp_INCLUDE_DIRS} ${rosbag_INCLUDE_DIRS})
  target_link_libraries(murk_ros1 INTERFACE ${rosbag_LIBRARIES} ${roscpp_LIBRARIES})
  set(ros_sources rosbag_source.cc rosbag_recorder.cc ros_messages.cc)
  set(ros_deps murk_ros1)
else()
  set(MURK_HAVE_ROS1 OFF CACHE INTERNAL "ROS1 found: bags and the murk_ros node are built")
  message(STATUS "murk: ROS1 not found (libroscpp-dev, librosbag-dev, ...): no bags, no murk_ros")
  set(ros_sources)
  set(ros_deps)
endif()

# The hardware path: sources of sensor data other than the simulator.  Never
# MuJoCo or OpenGL: models, Eigen, OpenCV, yaml-cpp and ROS1 only.
murk_folder_library(NAME drivers
  SOURCES euroc_dataset.cc euroc_recorder.cc kalibr_yaml.cc recording.cc rig_file.cc ${ros_sources}
  PUBLIC_DEPS murk_models
  PRIVATE_DEPS opencv_core opencv_imgcodecs yaml-cpp ${ros_deps})
if(MURK_HAVE_ROS1)
  target_compile_definitions(murk_drivers PRIVATE MURK_HAVE_ROSBAG)
endif()
