#!/usr/bin/env bash
# Builds the WebAssembly module and its npm package into build-wasm/ (Debian's emscripten):
# build-wasm/npm holds the package (frethand.mjs, frethand_wasm.mjs + .wasm, frethand.d.ts) and
# build-wasm/frethand-VERSION.tgz its `npm pack`. Installs what it needs first (scripts/deps.sh
# wasm). Extra arguments go to CMake. Two jobs at most: emscripten's compiles are slow and large.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh wasm
emcmake cmake -S . -B build-wasm -DCMAKE_BUILD_TYPE=Release -DFRETHAND_BUILD_TESTS=OFF \
  -DFRETHAND_BUILD_BENCH=OFF -DFRETHAND_BUILD_CLI=OFF -DFRETHAND_BUILD_EXAMPLES=OFF \
  -DFRETHAND_INSTALL=OFF "$@"
cmake --build build-wasm --target frethand_npm -j "$(( $(nproc) < 2 ? $(nproc) : 2 ))"
(cd build-wasm && npm pack ./npm --pack-destination . --loglevel=error >/dev/null)
echo "frethand: built build-wasm/npm and build-wasm/$(cd build-wasm && ls frethand-*.tgz)"
