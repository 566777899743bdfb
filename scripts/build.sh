#!/usr/bin/env bash
# Configures and builds frethand into build/ (Release, -O3). Extra arguments go to CMake,
# e.g. scripts/build.sh -DFRETHAND_NATIVE=ON for an AVX2+FMA build on this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 "$@"
cmake --build build -j "$(nproc)"
