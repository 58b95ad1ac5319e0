# murk_folder_library(NAME <folder> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
#
# Builds the library murk_<folder> from one top-level source folder.  Headers
# are included as "<folder>/<name>.h".  Each library sees only its own folder
# and the folders of the murk libraries it links, never the whole source tree:
# the include directory is a per-folder directory holding one symlink, so an
# #include of a folder the architecture forbids fails to compile.
#
# Which folder libraries a folder may link (the README's layout table); a
# folder that links another stops the configuration with the rule it broke.
# (murk_ompl and murk_ros1 wrap Debian's OMPL and ROS1, not folders.)
# The applications (apps/) sit above all of them and are not folder
# libraries.
set(murk_allowed_models "")
set(murk_allowed_sim "murk_models")
set(murk_allowed_estimator "murk_models")                 # never MuJoCo or GL
set(murk_allowed_controller "murk_models")                # never MuJoCo or GL
set(murk_allowed_drivers "murk_models")                   # the field computer's: never the simulator
set(murk_allowed_calibration "murk_models")               # a library like Kalibr's: no filter, no simulator
set(murk_allowed_harness "murk_models;murk_sim;murk_estimator;murk_controller;murk_drivers")

function(murk_folder_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT DEFINED murk_allowed_${ARG_NAME})
    message(FATAL_ERROR "murk_folder_library: ${ARG_NAME}/ has no rule in cmake/murk_folder_library.cmake")
  endif()
  foreach(dep IN LISTS ARG_PUBLIC_DEPS ARG_PRIVATE_DEPS)
    string(REGEX REPLACE "^murk_" "" folder "${dep}")
    if(DEFINED murk_allowed_${folder} AND NOT dep IN_LIST murk_allowed_${ARG_NAME})
      message(FATAL_ERROR "murk_folder_library: ${ARG_NAME}/ may not link ${dep} "
                          "(allowed: ${murk_allowed_${ARG_NAME}}; cmake/murk_folder_library.cmake)")
    endif()
  endforeach()
  set(view "${CMAKE_BINARY_DIR}/include_views/${ARG_NAME}")
  file(MAKE_DIRECTORY "${view}")
  if(NOT EXISTS "${view}/${ARG_NAME}")
    file(CREATE_LINK "${CMAKE_SOURCE_DIR}/${ARG_NAME}" "${view}/${ARG_NAME}" SYMBOLIC)
  endif()
  add_library(murk_${ARG_NAME} STATIC ${ARG_SOURCES})
  target_include_directories(murk_${ARG_NAME} PUBLIC "${view}")
  target_link_libraries(murk_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()
