find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

murk_folder_library(NAME sim
  SOURCES camera_geometry.cc image_motion.cc image_noise.cc imu_model.cc imu_vibration.cc mujoco_error.cc obscurant_imaging.cc
          obscurants.cc occupancy_builder.cc procedural_noise.cc renderer.cc rotor_model.cc surface_detail.cc
          thermal_camera.cc visible_camera.cc world.cc camera_system.cc image_view.cc
  PUBLIC_DEPS murk_models ${OpenCV_LIBS}
  PRIVATE_DEPS mujoco::mujoco PkgConfig::OSMESA)
