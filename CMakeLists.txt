cmake_minimum_required(VERSION 3.22)
project(rovio_workbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROVIO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROVIO_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ROVIO_BUILD_FUZZ "Build the libFuzzer targets (clang only: the fuzz preset, docs/fuzzing.md)" OFF)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# run.json's SHA-256 of the inputs (the workbench CLI only).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The workbench's fitting and training modules only: core/ and rovio-mapper use neither.
find_package(Ceres 2.0 REQUIRED)
# The robot module's HTTP (robot/ only). Debian's libcpp-httplib-dev ships a
# compiled library with a pkg-config file and no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(LIBSVM_INCLUDE_DIR svm.h PATH_SUFFIXES libsvm REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)
add_library(libsvm::libsvm UNKNOWN IMPORTED)
set_target_properties(libsvm::libsvm PROPERTIES IMPORTED_LOCATION "${LIBSVM_LIBRARY}"
                                                INTERFACE_INCLUDE_DIRECTORIES "${LIBSVM_INCLUDE_DIR}")

add_compile_options(-Wall -Wextra -Wno-sign-compare)

# Includes are rooted at the project: #include "core/robot_params.h".
include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(datasets)
add_subdirectory(eval)
add_subdirectory(calib)
add_subdirectory(classify)
add_subdirectory(reports)
add_subdirectory(robot)
add_subdirectory(apps)

if(ROVIO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROVIO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# The fuzz targets' bodies (a library the regression test links too) and, with
# ROVIO_BUILD_FUZZ, one libFuzzer executable per target.
if(ROVIO_BUILD_FUZZ OR ROVIO_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
