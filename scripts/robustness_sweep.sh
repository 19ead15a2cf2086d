#!/usr/bin/env bash
# The map across worlds and robots: for every world x robot, render a
# synthetic dataset, calibrate the robot on it, evaluate the map section with
# the calibrated file, and judge four numbers of each metrics.json against the
# goals (docs/metrics.md, "scripts/robustness_sweep.sh"):
#   accuracy (mean distance occupied cell -> true footprint)   <= 5 cm
#   occupied cells more than 20 cm off (1 - precision@0.20 m)  <= 2 %
#   obstacles within 1.5 m of a station mapped                 >= 90 %
#   free cells no viewpoint sees (false free)                  <= 1 %
# Writes OUT/sweep.md (also on stdout) and OUT/sweep.json; each run in
# OUT/WORLD-ROBOT/ (dataset/, params.json, report/, log.txt).
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: scripts/robustness_sweep.sh [options]

For each world and robot: rovio synth D --world W --robot R --sets calibration,chessboard,scan --seed S,
rovio calibrate D --out P.json, rovio evaluate D --params P.json --report R --sections map;
then a Markdown table of map accuracy, cells > 20 cm off, obstacles mapped and false free
against their goals (<= 5 cm, <= 2 %, >= 90 %, <= 1 %), failures marked.

Options:
  --worlds a,b,c   worlds (default: every built-in world of `rovio synth --list-worlds` but range)
  --robots a,b     robots (default: rovio-a,rovio-b)
  --out DIR        output folder (default: robustness-sweep)
  --build DIR      build folder holding apps/rovio (default: build/release)
  --seed S         synth seed (default: 1)
  --jobs N         runs at once (default: 1)
  --quiet          no progress on stderr
  --help           this text

Exit 0 when every run finished (whatever the goals say), 1 when a run failed, 2 for bad usage.
EOF
}

die() {
  echo "robustness_sweep: $*" >&2
  exit 2
}

worlds="" robots="rovio-a,rovio-b" out="robustness-sweep" build="build/release" seed=1 jobs=1 quiet=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --worlds | --robots | --out | --build | --seed | --jobs)
      [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value (see --help)"
      value="$2"
      case "$1" in
        --worlds) worlds="$value" ;;
        --robots) robots="$value" ;;
        --out) out="$value" ;;
        --build) build="$value" ;;
        --seed) seed="$value" ;;
        --jobs) jobs="$value" ;;
      esac
      shift 2
      ;;
    --quiet) quiet=1 && shift ;;
    --help | -h) usage && exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "--jobs: expected a positive integer, found '$jobs'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed: expected a non-negative integer, found '$seed'"
rovio="$build/apps/rovio"
[[ -x "$rovio" ]] || die "$rovio: not found (build first: cmake --build $build)"
command -v jq >/dev/null || die "jq: not found (apt-get install jq)"
if [[ -z "$worlds" ]]; then
  worlds="$("$rovio" synth --list-worlds | grep -vx range | paste -sd, -)"
  [[ -n "$worlds" ]] || die "rovio synth --list-worlds listed no world"
fi
IFS=, read -r -a world_list <<<"$worlds"
IFS=, read -r -a robot_list <<<"$robots"
[[ ${#world_list[@]} -gt 0 ]] || die "--worlds: empty list"
[[ ${#robot_list[@]} -gt 0 ]] || die "--robots: empty list"
mkdir -p "$out"

say() {
  [[ $quiet == 1 ]] || echo "robustness_sweep: $*" >&2
}

# One world x robot in OUT/W-R: the commands' output in log.txt, the exit
# status in status.
run_one() {
  local world="$1" robot="$2" dir="$out/$1-$2"
  mkdir -p "$dir"
  rm -f "$dir/status" "$dir/report/metrics.json"
  : >"$dir/log.txt"
  stage() {
    say "$world $robot: $1"
    shift
    "$@" >>"$dir/log.txt" 2>&1
  }
  local status=0
  stage synth "$rovio" synth "$dir/dataset" --world "$world" --robot "$robot" --sets calibration,chessboard,scan \
    --seed "$seed" --force --quiet &&
    stage calibrate "$rovio" calibrate "$dir/dataset" --out "$dir/params.json" --quiet &&
    stage "evaluate (map)" "$rovio" evaluate "$dir/dataset" --params "$dir/params.json" --report "$dir/report" \
      --sections map --quiet ||
    status=$?
  echo "$status" >"$dir/status"
  if [[ $status -ne 0 ]]; then
    echo "robustness_sweep: $world $robot failed (exit $status): $(tail -n 1 "$dir/log.txt"); log $dir/log.txt" >&2
  else
    say "$world $robot: done"
  fi
}

for world in "${world_list[@]}"; do
  for robot in "${robot_list[@]}"; do
    while [[ $(jobs -rp | wc -l) -ge $jobs ]]; do wait -n || true; done
    run_one "$world" "$robot" &
  done
done
wait

# One JSON object per run: the four numbers, their goals' verdicts, the counts behind them.
runs=()
failed=0
for world in "${world_list[@]}"; do
  for robot in "${robot_list[@]}"; do
    dir="$out/$world-$robot"
    if [[ "$(cat "$dir/status" 2>/dev/null)" == 0 && -f "$dir/report/metrics.json" ]]; then
      runs+=("$(jq -c --arg world "$world" --arg robot "$robot" --arg dir "$dir" '
        .map as $m
        | ($m.f1["0.20"].precision // null) as $p
        | {world: $world, robot: $robot, dir: $dir, status: "ok",
           map_status: .sections.map.status,
           accuracy_m: ($m.accuracy_m // null),
           off_20cm_fraction: (if $p == null then null else 1 - $p end),
           obstacles_mapped_fraction: ($m.obstacles_mapped_fraction // null),
           false_free_fraction: ($m.false_free_fraction // null),
           occupied_cells: ($m.occupied_cells // null), obstacles_near: ($m.obstacles_near // null),
           obstacles_mapped: ($m.obstacles_mapped // null), free_cells: ($m.free_cells // null),
           false_free_cells: ($m.false_free_cells // null), reasons: ($m.reasons // {})}
        | .pass = {accuracy: (.accuracy_m != null and .accuracy_m <= 0.05),
                   off_20cm: (.off_20cm_fraction != null and .off_20cm_fraction <= 0.02),
                   obstacles_mapped: (.obstacles_mapped_fraction != null and .obstacles_mapped_fraction >= 0.90),
                   false_free: (.false_free_fraction != null and .false_free_fraction <= 0.01)}' \
        "$dir/report/metrics.json")")
    else
      failed=1
      runs+=("$(jq -nc --arg world "$world" --arg robot "$robot" --arg dir "$dir" \
        '{world: $world, robot: $robot, dir: $dir, status: "failed", log: ($dir + "/log.txt")}')")
    fi
  done
done

printf '%s\n' "${runs[@]}" | jq -s --argjson seed "$seed" '{
  format: "rovio-sweep", version: 1, seed: $seed,
  goals: {accuracy_m: {max: 0.05}, off_20cm_fraction: {max: 0.02}, obstacles_mapped_fraction: {min: 0.90},
          false_free_fraction: {max: 0.01}},
  definitions: {accuracy_m: "map.accuracy_m: mean distance of occupied cells to the nearest true footprint",
                off_20cm_fraction: "1 - map.f1[0.20].precision: occupied cells more than 0.20 m from the truth",
                obstacles_mapped_fraction: "map.obstacles_mapped_fraction: non-wall footprints within 1.5 m of a station with an occupied cell within 0.10 m",
                false_free_fraction: "map.false_free_fraction: free cells no step viewpoint sees"},
  runs: .}' >"$out/sweep.json.partial"
mv "$out/sweep.json.partial" "$out/sweep.json"

# The Markdown table: one row per run, a failed goal marked.
jq -r '
  def fixed(d): (. * pow(10; d) | round) as $n | ($n | tostring) as $s
    | if d == 0 then $s
      else ((("0" * (d + 1 - ($s | length))) // "") + $s) as $p | $p[0:-d] + "." + $p[-d:]
      end;
  def cell(v; scale; unit; digits; ok):
    if v == null then "– **FAIL**"
    else (v * scale | fixed(digits)) + " " + unit + (if ok then "" else " **FAIL**" end)
    end;
  "| world | robot | accuracy (goal <= 5 cm) | cells > 20 cm off (<= 2 %) | obstacles mapped (>= 90 %) | false free (<= 1 %) |",
  "|---|---|---|---|---|---|",
  (.runs[] |
    if .status != "ok" then "| \(.world) | \(.robot) | run failed: \(.log) | | | |"
    else "| \(.world) | \(.robot) | \(cell(.accuracy_m; 100; "cm"; 2; .pass.accuracy)) | \(cell(.off_20cm_fraction; 100; "%"; 2; .pass.off_20cm)) | \(cell(.obstacles_mapped_fraction; 100; "%"; 1; .pass.obstacles_mapped))\(if .obstacles_near != null then " (\(.obstacles_mapped)/\(.obstacles_near))" else "" end) | \(cell(.false_free_fraction; 100; "%"; 2; .pass.false_free))\(if .free_cells != null then " (\(.false_free_cells)/\(.free_cells))" else "" end) |"
    end)' "$out/sweep.json" >"$out/sweep.md.partial"
{
  echo
  echo "Seed $seed; each run in $out/WORLD-ROBOT/ (report/report.html). accuracy: map.accuracy_m; cells > 20 cm off:"
  echo "1 - map.f1[0.20].precision; obstacles mapped: map.obstacles_mapped_fraction (mapped/near); false free:"
  echo "map.false_free_fraction (false-free/free cells). docs/metrics.md."
} >>"$out/sweep.md.partial"
mv "$out/sweep.md.partial" "$out/sweep.md"
cat "$out/sweep.md"
say "wrote $out/sweep.md and $out/sweep.json"
exit "$failed"
