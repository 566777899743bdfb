#!/usr/bin/env bash
# The README's test command: install, build into build/, run the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
if [[ -f tests/alphatab/package-lock.json ]]; then
  (cd tests/alphatab && npm ci --no-audit --no-fund --loglevel=error)
fi
scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
