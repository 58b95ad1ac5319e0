find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d)

# The paper's method.  Never MuJoCo or OpenGL: models, Eigen and OpenCV only.
murk_folder_library(NAME estimator
  SOURCES entropy_mask.cc feature_candidates.cc ekf_state.cc propagation.cc patch.cc state_helper.cc
          initialization.cc photometric_update.cc feature_manager.cc health_monitor.cc zero_velocity.cc ekf.cc
          reorder_buffer.cc filter_session.cc
  PUBLIC_DEPS murk_models opencv_core opencv_imgproc opencv_features2d)
