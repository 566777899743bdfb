#!/usr/bin/env bash
# The README's main command: install, build into build/, run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
build/bin/frethand_pose_demo
