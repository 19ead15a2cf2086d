#pragma once

// The fuzz targets (docs/fuzzing.md): one function per parser of outside input,
// each calling what the command line calls on the bytes given. Every input must
// end in a value or the project's input error (rovio::InputError; for the
// Rovio's HTTP replies robot/rovio_report.h's ReplyFormatError, the error that
// parser documents); the targets catch those and nothing else, so any other
// exception, a crash or a sanitizer report is a bug.
//
// File-based loaders get the input in a file of a fixed name under
// FuzzScratchDir() (one folder per process), written once per run.
//
// tests/fuzz/fuzz_main.cc wraps one of them in LLVMFuzzerTestOneInput;
// tests/fuzz_regression_test.cc runs tests/fuzz/regressions/<target>/* (and the
// seed corpora) through them under the normal build.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rovio::fuzz {

using FuzzFunction = void (*)(const uint8_t* data, size_t size);

struct FuzzTarget {
  const char* name;  // as in tests/fuzz/{corpus,dict,regressions}/<name>
  FuzzFunction run;
  const char* calls;  // what it calls, for docs and messages
};

// Every target, in the order scripts/fuzz.sh runs them.
const std::vector<FuzzTarget>& FuzzTargets();
// nullptr when unknown.
const FuzzTarget* FindFuzzTarget(const std::string& name);

// /tmp/rovio-fuzz-<pid>: the fixed folder of this process's input files.
const std::string& FuzzScratchDir();

void FuzzOne_robot_params(const uint8_t* data, size_t size);
void FuzzOne_ranging_section(const uint8_t* data, size_t size);
void FuzzOne_colors_section(const uint8_t* data, size_t size);
void FuzzOne_dataset(const uint8_t* data, size_t size);
void FuzzOne_column_truth(const uint8_t* data, size_t size);
void FuzzOne_scene(const uint8_t* data, size_t size);
void FuzzOne_points_csv(const uint8_t* data, size_t size);
void FuzzOne_xy_csv(const uint8_t* data, size_t size);
void FuzzOne_calibration_table(const uint8_t* data, size_t size);
void FuzzOne_labelme(const uint8_t* data, size_t size);
void FuzzOne_coco(const uint8_t* data, size_t size);
void FuzzOne_coco_rle(const uint8_t* data, size_t size);
void FuzzOne_rovio_report(const uint8_t* data, size_t size);
void FuzzOne_nav_response(const uint8_t* data, size_t size);
void FuzzOne_ros_map(const uint8_t* data, size_t size);
void FuzzOne_sim_rovio(const uint8_t* data, size_t size);

}  // namespace rovio::fuzz
