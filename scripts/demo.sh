#!/usr/bin/env bash
# The main job: set up, render the default synthetic Rovio world, then map its
# scans with the runtime mapper and the robot's true parameters.
# Usage: scripts/demo.sh [OUT_DIR]   (default: demo-out/)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release
out="${1:-demo-out}"
build/release/apps/rovio synth "$out/dataset" --force
build/release/apps/rovio-mapper --params "$out/dataset/robot_truth.params.json" --scan "$out/dataset" --out "$out/map"
echo "demo: the map is $out/map/map.png (ROS map: $out/map/map.yaml, poses and ranges: $out/map/scan.json)"
