cmake_minimum_required(VERSION 3.22)
project(murk LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MURK_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(MURK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(MURK_WERROR)
  add_compile_options(-Werror)
endif()
if(MURK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned allocator, which cannot free
  # what Debian's (unsanitized) OMPL allocated with malloc; both mallocs align
  # to 16 bytes on x86-64, so keep Eigen's default allocator.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(mujoco 2.2.2 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Ceres REQUIRED)
find_package(ompl REQUIRED)
find_package(Threads REQUIRED)

# OMPL 1.5 exports variables, not a target.  OMPL_LIBRARIES also lists the
# Boost libraries libompl itself links (Debian ships no -dev links for them
# with libompl-dev); murk needs only libompl, the first entry.
list(GET OMPL_LIBRARIES 0 murk_ompl_library)
add_library(murk_ompl INTERFACE)
target_include_directories(murk_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(murk_ompl INTERFACE ${murk_ompl_library})

include(cmake/murk_folder_library.cmake)

# One library per source folder; each links only what
# shared/docs/architecture.md allows (see cmake/murk_folder_library.cmake).
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(estimator)
add_subdirectory(controller)
add_subdirectory(drivers)
add_subdirectory(calibration)
add_subdirectory(harness)
add_subdirectory(apps)

enable_testing()
add_subdirectory(tests)
