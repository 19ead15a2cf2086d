#!/usr/bin/env bash
# Mutation check of the test suite: applies each deliberate bug in tests/mutants/
# (NN-short-name.patch, one unified diff each) to a scratch copy of the source
# tree, rebuilds it incrementally, runs the tests its header names and records
# whether they failed (killed) or passed (survived); then reverts the patch and
# checks the revert. Prints a table; exits non-zero if any mutant survived or
# could not be run. docs/testing.md describes the patch header.
#
# Usage: scripts/mutants.sh [PATTERN]   (PATTERN: a substring of the patch names, e.g. 07 or map-output)
# Environment: ROVIO_MUTANT_TIMEOUT (seconds per test, default 600), ROVIO_MUTANT_JOBS (default 2).
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
pattern="${1:-}"
work="$root/build/mutants"
src="$work/src"
bld="$work/build"
timeout_s="${ROVIO_MUTANT_TIMEOUT:-600}"
jobs="${ROVIO_MUTANT_JOBS:-2}"
mkdir -p "$src" "$work/logs"

# The scratch copy: every file of the tree but build/ and .git/, copied only
# when its content differs (so unchanged files keep their objects and a file
# reverted by an earlier run is rebuilt).
sync_tree() {
  (cd "$root" && find . \( -path ./build -o -path ./.git \) -prune -o -type f -print) | while IFS= read -r f; do
    if ! cmp -s "$root/$f" "$src/$f"; then
      mkdir -p "$(dirname "$src/$f")"
      cp "$root/$f" "$src/$f"
    fi
  done
}
echo "mutants: syncing the source tree into $src" >&2
sync_tree
if [ ! -f "$bld/build.ninja" ]; then
  cmake -S "$src" -B "$bld" -G Ninja -DCMAKE_BUILD_TYPE=Release -DROVIO_BUILD_BENCH=OFF >"$work/logs/configure.log" 2>&1 ||
    { echo "mutants: configure failed, see $work/logs/configure.log" >&2; exit 2; }
fi

# A header field of a patch: "# caught-by: REGEX" -> REGEX.
field() { sed -n "s/^# $2: *//p" "$1" | head -n 1; }

patches=()
for p in "$root"/tests/mutants/*.patch; do
  [ -e "$p" ] || continue
  case "$(basename "$p")" in *"$pattern"*) patches+=("$p") ;; esac
done
((${#patches[@]})) || { echo "mutants: no patch matches '$pattern'" >&2; exit 2; }

rows=()
survived=0
errors=0
for p in "${patches[@]}"; do
  name="$(basename "$p" .patch)"
  regex="$(field "$p" caught-by)"
  targets="$(field "$p" build)"
  log="$work/logs/$name.log"
  started=$(date +%s)
  result="" killer=""
  if [ -z "$regex" ]; then
    result="ERROR" killer="no '# caught-by:' line"
  fi
  if [ -z "$targets" ]; then targets="${regex%%\\.*}"; targets="${targets#^}"; fi
  built_targets="${built_targets:-} $targets"
  files="$(sed -n 's|^+++ b/\([^[:space:]]*\).*|\1|p' "$p")"
  if [ -z "$result" ] && ! (cd "$src" && patch -p1 --dry-run -s <"$p" >"$log" 2>&1); then
    result="ERROR" killer="does not apply"
  fi
  if [ -z "$result" ]; then
    (cd "$src" && patch -p1 -s <"$p") >>"$log" 2>&1
    # shellcheck disable=SC2086
    if ! ninja -C "$bld" -j "$jobs" $targets >>"$log" 2>&1; then
      result="ERROR" killer="does not build"
    else
      count=$(cd "$bld" && ctest -N -R "$regex" 2>/dev/null | sed -n 's/^Total Tests: //p')
      if [ "${count:-0}" -eq 0 ]; then
        result="ERROR" killer="no test matches $regex"
      elif (cd "$bld" && ctest -R "$regex" --timeout "$timeout_s" -j "$jobs" --output-on-failure >>"$log" 2>&1); then
        result="SURVIVED" killer="($count tests passed)"
      else
        result="killed"
        killer="$(sed -n 's/^[[:space:]]*[0-9]* - \([^ ]*\) (.*/\1/p' "$log" | head -n 3 | paste -sd ' ')"
      fi
    fi
    (cd "$src" && patch -R -p1 -s <"$p") >>"$log" 2>&1
    for f in $files; do
      if ! cmp -s "$root/$f" "$src/$f"; then
        echo "mutants: $name: revert left $f different from the tree; restoring it" >&2
        cp "$root/$f" "$src/$f"
      fi
      touch "$src/$f"  # rebuilt by the next build, whatever the mutant compiled
    done
  fi
  case "$result" in SURVIVED) survived=$((survived + 1)) ;; ERROR) errors=$((errors + 1)) ;; esac
  seconds=$(($(date +%s) - started))
  rows+=("$(printf '%-40s %-9s %5ss  %s' "$name" "$result" "$seconds" "$killer")")
  echo "mutants: ${rows[-1]}" >&2
done
# Leave the targets the mutants rebuilt matching the tree again.
# shellcheck disable=SC2086
ninja -C "$bld" -j "$jobs" ${built_targets:-} >"$work/logs/final-build.log" 2>&1 || true

printf '\n%-40s %-9s %6s  %s\n' "mutant" "result" "time" "killed by (first failing tests)"
printf '%s\n' "${rows[@]}"
echo
echo "mutants: ${#patches[@]} run, $((${#patches[@]} - survived - errors)) killed, $survived survived, $errors errors (logs in $work/logs)"
((survived == 0 && errors == 0))
