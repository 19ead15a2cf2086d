#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang-14, ASan + UBSan) and runs each for
# SECONDS_PER_TARGET seconds (default 60) on a copy of its seed corpus with its dictionary, then
# prints one line per target: executions, coverage (cov, ft) and crashes. docs/fuzzing.md.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]
#   FUZZ_TARGETS="coco ros_map"  only these targets (default: all, fastest first)
#   FUZZ_RUNS=1000000            also stop a target after this many executions
#   FUZZ_JOBS=2                  build jobs (default: nproc)
# Exit status: 0 when no target crashed, 1 when one did (the inputs are in
# build/fuzz/artifacts/<target>/), 2 on a setup or build problem.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz: SECONDS_PER_TARGET must be a whole number, got '$seconds'" >&2; exit 2; }

# The fuzz build's own toolchain, which scripts/setup.sh does not install: this script installs nothing.
fuzz_packages=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${fuzz_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fuzz: missing Debian packages ${missing[*]} (sudo apt-get install ${missing[*]}; and scripts/setup.sh for the rest)" >&2
  exit 2
fi

# Fastest first (the order of tests/fuzz/fuzz_targets.cc's FuzzTargets()).
all_targets=(nav_response rovio_report points_csv xy_csv calibration_table coco_rle ros_map column_truth
             labelme coco robot_params ranging_section colors_section dataset scene sim_rovio)
read -r -a targets <<<"${FUZZ_TARGETS:-${all_targets[*]}}"

build=build/fuzz
cmake --preset fuzz >&2 || exit 2
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$build" -j "${FUZZ_JOBS:-$(nproc)}" --target "${build_targets[@]}" >&2 || exit 2

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
runs_flag=()
[ -n "${FUZZ_RUNS:-}" ] && runs_flag=(-runs="$FUZZ_RUNS")

printf '%-18s %12s %8s %8s %8s %8s\n' target executions cov ft crashes seconds
crashed=0
for t in "${targets[@]}"; do
  corpus="$build/corpus-work/$t"
  artifacts="$build/artifacts/$t"
  log="$build/logs/$t.log"
  # A fresh copy of the seeds each time (libFuzzer adds to its corpus folder), and the
  # artifacts of this run only.
  rm -rf "$corpus" "$artifacts"
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  cp tests/fuzz/corpus/"$t"/* "$corpus"/
  start=$(date +%s)
  status=0
  "$build/tests/fuzz/fuzz_$t" -dict="tests/fuzz/dict/$t.dict" -rss_limit_mb=2048 -timeout=10 \
    -max_total_time="$seconds" "${runs_flag[@]}" -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$corpus" >"$log" 2>&1 || status=$?
  elapsed=$(($(date +%s) - start))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  crashes=$(find "$artifacts" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
    -o -name 'oom-*' \) | wc -l)
  # A run that died without leaving an input (a sanitizer abort during start-up) counts too.
  if ((crashes == 0 && status != 0)); then crashes=1; fi
  printf '%-18s %12s %8s %8s %8s %8s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$crashes" "$elapsed"
  if ((crashes > 0)); then
    crashed=1
    echo "  -> $log, inputs in $artifacts/" >&2
  fi
done
exit "$crashed"
