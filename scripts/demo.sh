#!/usr/bin/env bash
# The main job: set up, then render the default synthetic Rovio world and print a summary.
# Usage: scripts/demo.sh [OUT_DIR]   (default: demo-out/)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release
out="${1:-demo-out}"
build/release/apps/rovio synth "$out/dataset" --force
