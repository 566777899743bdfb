#!/usr/bin/env bash
# The README's main command: install what playing a tab needs, build the tool and its viewer into
# build/ (no tests or benchmarks), play the demo tab with the shipped model.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh main
# The viewer's bundle (frethand view): three.js and esbuild, pinned by its package-lock.json.
(cd src/viewer && npm ci --no-audit --no-fund --loglevel=error)
scripts/build.sh -DFRETHAND_BUILD_TESTS=OFF -DFRETHAND_BUILD_BENCH=OFF
mkdir -p out
# The shipped Baseline model (weights_tool/models/baseline.fhm) with IK refinement, 60 fps; both
# hands (the picking hand procedural, with its plectrum).
build/bin/frethand play examples/tabs/demo.txt -o out/demo.gltf
build/bin/frethand play examples/tabs/demo.txt -o out/demo.bvh
build/bin/frethand eval examples/tabs/demo.txt
echo "wrote out/demo.gltf (+ out/demo.bin) and out/demo.bvh: open them in Blender, a glTF viewer or frethand view"
