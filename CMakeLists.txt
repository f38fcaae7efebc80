cmake_minimum_required(VERSION 3.16)
project(saga VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "SAGA: self-attention, goal-aware anchor-based local planner for quadrotors")

option(SAGA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SAGA_BUILD_BENCHMARKS "Build the Google Benchmark programs under perf/" ON)
option(SAGA_BUILD_APPS "Build the saga command line" ON)
option(SAGA_WITH_TORCH "Build the LibTorch modules (model, train, plan)" ON)
option(SAGA_SANITIZE "Build everything with -fsanitize=address,undefined (scripts/sanitize.sh)" OFF)
option(SAGA_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (clang; implies SAGA_SANITIZE)" OFF)
set(SAGA_WITH_ROS AUTO CACHE STRING "Build the ROS 1 nodes under ros/: ON, OFF or AUTO (when roscpp is found)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "saga: no build type given; Release is recommended (-DCMAKE_BUILD_TYPE=Release)")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nanoflann REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(SAGA_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()

if(SAGA_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SAGA_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(SAGA_SANITIZE ON)
  # Coverage for the fuzzers' feedback in every library; the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SAGA_SANITIZE)
  # Any report is a failure: UBSan does not recover, so a test that triggers it fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # LibTorch is built without RTTI checks of ours; its classes would trip UBSan's vptr check.
    add_compile_options(-fno-sanitize=vptr)
  endif()
endif()

set(SAGA_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}/configs")

add_subdirectory(src)

if(SAGA_BUILD_APPS)
  add_subdirectory(apps/saga)
  add_subdirectory(examples/cpp)
endif()

if(SAGA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SAGA_BUILD_BENCHMARKS)
  add_subdirectory(perf)
endif()

# The Python package (python/): when Debian's pybind11-dev is there (or SAGA_WITH_PYTHON=ON).
if(NOT SAGA_WITH_PYTHON STREQUAL "OFF" AND NOT SAGA_SANITIZE AND SAGA_BUILD_APPS)
  find_path(SAGA_PYBIND11_INCLUDE pybind11/pybind11.h)
  if(SAGA_PYBIND11_INCLUDE OR SAGA_WITH_PYTHON STREQUAL "ON")
    add_subdirectory(python)
  else()
    message(STATUS "saga: pybind11 not found; the Python package (python/) is not built")
  endif()
endif()

# The ROS 1 nodes (ros/): with LibTorch, when Debian's roscpp is there (or SAGA_WITH_ROS=ON).
if(SAGA_WITH_TORCH AND NOT SAGA_WITH_ROS STREQUAL "OFF" AND NOT SAGA_SANITIZE)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(SAGA_ROSCPP_PROBE QUIET roscpp)
  endif()
  if(SAGA_ROSCPP_PROBE_FOUND OR SAGA_WITH_ROS STREQUAL "ON")
    add_subdirectory(ros)
    set(SAGA_HAVE_ROS ON)
  else()
    message(STATUS "saga: roscpp not found; the ROS nodes (ros/) are not built")
  endif()
endif()

if(SAGA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# --- install + export so that find_package(saga) works ------------------------------------
install(DIRECTORY include/saga DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/saga/configs)
# The shipped models, where an installed saga finds model names (plan/stack/planner_registry.hpp).
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/saga/models FILES_MATCHING PATTERN "*.pt" PATTERN "*.yaml")
install(EXPORT sagaTargets NAMESPACE saga:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/saga)
configure_package_config_file(cmake/sagaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sagaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/saga)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sagaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sagaConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sagaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/saga)
