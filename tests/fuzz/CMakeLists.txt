# Fuzz targets for every parser of outside input (docs/fuzzing.md).
#
# rovio_fuzz_targets: the targets' bodies (fuzz_targets.h), plain C++ that any
# compiler builds; tests/fuzz_regression_test.cc runs the committed crash inputs
# (tests/fuzz/regressions/<target>/) and the seed corpora through it under the
# normal build. With ROVIO_BUILD_FUZZ (the `fuzz` preset: clang-14, the
# libraries compiled with -fsanitize=fuzzer-no-link,address,undefined), one
# libFuzzer executable fuzz_<target> per target, linked with
# -fsanitize=fuzzer,address,undefined. scripts/fuzz.sh builds and runs them.

set(ROVIO_FUZZ_TARGETS
  robot_params ranging_section colors_section
  dataset column_truth scene
  points_csv xy_csv calibration_table
  labelme coco coco_rle
  rovio_report nav_response
  ros_map sim_rovio)

add_library(rovio_fuzz_targets STATIC fuzz_targets.cc)
target_link_libraries(rovio_fuzz_targets PUBLIC rovio::core rovio::datasets rovio::calib rovio::dataset_import
                                                rovio::robot)

if(ROVIO_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROVIO_BUILD_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  foreach(target ${ROVIO_FUZZ_TARGETS})
    add_executable(fuzz_${target} fuzz_main.cc)
    target_compile_definitions(fuzz_${target} PRIVATE ROVIO_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE rovio_fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
  add_custom_target(fuzz_all)
  foreach(target ${ROVIO_FUZZ_TARGETS})
    add_dependencies(fuzz_all fuzz_${target})
  endforeach()
endif()
