cmake_minimum_required(VERSION 3.20)
project(mcrsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MCRSIM_WERROR "Treat compiler warnings as errors" OFF)
option(MCRSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MCRSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MCRSIM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MCRSIM_WITH_ROS "Build the ROS 1 bridge (mcrsim ros) when Debian's ROS packages are found" ON)

include(cmake/warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
include(cmake/ceres.cmake)
include(cmake/python.cmake)

# One static library per subsystem; `mcrsim::mcrsim` links them all.
add_subdirectory(src/mcrsim)
set(MCRSIM_ROS_FOUND FALSE)
if(MCRSIM_WITH_ROS)
  add_subdirectory(ros)
endif()
if(NOT MCRSIM_ONLY)
  add_subdirectory(web)  # mcrsim serve: server library and page
endif()
add_subdirectory(apps/mcrsim)

if(MCRSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  add_subdirectory(ros/tests)
endif()

if(MCRSIM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The Python package and its pytest suites (after the tests: they are registered with CTest).
if(MCRSIM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
