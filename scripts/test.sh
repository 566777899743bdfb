#!/usr/bin/env bash
# The README's test command: install the test tools, build everything into build/, run the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh test
# npm oracles and tools, pinned by their package-lock.json files.
for dir in tests/alphatab tests/gltf src/viewer examples/web; do
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
done
scripts/build.sh -DFRETHAND_BUILD_TESTS=ON -DFRETHAND_BUILD_BENCH=ON
scripts/build_wasm.sh   # the web build that the wasm tests run (web/tests.cmake)
ctest --test-dir build --output-on-failure -j "$(nproc)"
