#!/usr/bin/env bash
# Set up, build and run the test suite: the whole suite in the release build,
# then the tests of every parser and writer of outside input under
# AddressSanitizer + UndefinedBehaviorSanitizer (`asan` preset).
# Usage: scripts/test.sh [release|asan]   (default: both, release first)
set -euo pipefail
cd "$(dirname "$0")/.."
presets=("$@")
((${#presets[@]})) || presets=(release asan)
for preset in "${presets[@]}"; do
  case "$preset" in
    release | asan) ;;
    *) echo "scripts/test.sh: unknown preset '$preset' (release or asan)" >&2; exit 2 ;;
  esac
done

# Under the sanitizers: the tests of the parsers, the readers and writers of
# files and the robot's HTTP client and server: 198 tests, about 3 minutes on 2
# cores (the whole suite under ASan is not yet measured to fit CI's 90 minutes
# after the release suite). `ctest --preset asan` runs all of them.
asan_tests=(json_fields_test robot_params_test dataset_test points_csv_test dataset_import_test
  rovio_report_test rovio_client_test fuzz_regression_test input_limits_test ros_map_test scene_test
  crash_safe_writes_test output_lock_test params_examples_test cli_test sim_server_cli_test dataset_cli_test)
asan_regex="^($(IFS='|'; echo "${asan_tests[*]}"))\\."

for preset in "${presets[@]}"; do
  start=$(date +%s)
  scripts/setup.sh "$preset"
  if [ "$preset" = asan ]; then
    # Stop at the first report, with a stack; leaks count as failures.
    export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=0"
    export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
    ctest --preset asan -j "$(nproc)" -R "$asan_regex"
  else
    ctest --preset release -j "$(nproc)"
  fi
  echo "scripts/test.sh: $preset suite passed in $(($(date +%s) - start)) s (build included)" >&2
done
