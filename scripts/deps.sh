#!/usr/bin/env bash
# Installs what frethand needs from Debian 12 packages (and nothing else). Idempotent.
# Runs apt-get as root, or through sudo when started as a normal user.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libglm-dev          # the header-only core
  libpugixml-dev zlib1g-dev         # tab readers (frethand::io)
  doctest-dev libbenchmark-dev      # tests, benchmarks
  nlohmann-json3-dev blender        # export tests: glTF read back, Blender imports BVH and GLB
  clang-14 libclang-rt-14-dev clang-format  # fuzzers, sanitizer runtime, format check
  python3 python3-numpy python3-scipy python3-torch python3-matplotlib libopenblas0-pthread
  nodejs npm                        # the alphaTab oracle, glTF validator, viewer (npm registry)
  chromium fonts-liberation         # the viewer test and frethand render (headless, never downloaded)
  mono-mcs mono-runtime libmono-system-core4.0-cil  # the C# (Unity) binding check of the C ABI
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# A Node.js from elsewhere (e.g. nodesource) already provides node and npm.
if command -v node >/dev/null && command -v npm >/dev/null; then
  missing=("${missing[@]/nodejs/}")
  missing=("${missing[@]/npm/}")
fi
read -r -a missing <<<"${missing[*]}"

if ((${#missing[@]})); then
  as_root=()
  [[ $(id -u) -eq 0 ]] || as_root=(sudo)
  echo "frethand: installing ${missing[*]}"
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
