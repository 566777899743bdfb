#!/usr/bin/env bash
# The README's main command: install, build into build/, run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
mkdir -p out
# The shipped Baseline model (weights_tool/models/baseline.fhm) with IK refinement, 60 fps.
build/bin/frethand play examples/tabs/demo.txt -o out/demo.gltf
build/bin/frethand play examples/tabs/demo.txt -o out/demo.bvh
build/bin/frethand eval examples/tabs/demo.txt
echo "wrote out/demo.gltf (+ out/demo.bin) and out/demo.bvh: open them in Blender, a glTF viewer or frethand view"
