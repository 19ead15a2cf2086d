#!/usr/bin/env bash
# The main job, as for a new Rovio: set up, render the default synthetic world,
# calibrate the robot from its calibration frames, retrain the target colours
# on its labelled frames, map the world's scans with the runtime mapper and the
# exported parameter file, classify held-out colour frames, and evaluate the
# exported file on a second dataset of the same robot (another seed: data the
# calibration never saw) with `rovio evaluate`.
# Usage: scripts/demo.sh [OUT_DIR]   (default: demo-out/)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release
out="${1:-demo-out}"
bin=build/release/apps
"$bin/rovio" synth "$out/dataset" --force
"$bin/rovio" calibrate "$out/dataset" --out "$out/calibrated.params.json" --report "$out/calibration"
"$bin/rovio" train-colors "$out/dataset" --params "$out/calibrated.params.json" --out "$out/rovio.params.json" \
  --report "$out/colors"
"$bin/rovio-mapper" --params "$out/rovio.params.json" --scan "$out/dataset" --out "$out/map"
# Held-out down-head colour frames (the colours set's test split).
"$bin/rovio" classify --params "$out/rovio.params.json" --out "$out/classify" \
  "$out"/dataset/images/colors_00{7,8}.jpg "$out"/dataset/images/colors_01{7,8}.jpg
# Data the calibration never saw: the same robot and world, another seed.
"$bin/rovio" synth "$out/dataset-seed2" --seed 2 --sets calibration,scan,colors --force
"$bin/rovio" evaluate "$out/dataset-seed2" --params "$out/rovio.params.json" --report "$out/evaluation"
echo "demo: parameter file $out/rovio.params.json; calibration report $out/calibration/report.html;" \
     "colours report $out/colors/report.html; map $out/map/map.png (ROS: map.yaml, poses, ranges, targets: scan.json);" \
     "targets $out/classify/targets.json; accuracy report $out/evaluation/report.html"
