#!/usr/bin/env bash
# Installs what frethand needs from Debian 12 packages (and nothing else). Idempotent.
# Runs apt-get as root, or through sudo when started as a normal user.
#   scripts/deps.sh main   what playing a tab needs: the compiler, the library's and the readers'
#                          headers, Node.js for the browser viewer's bundle (frethand view)
#   scripts/deps.sh test   main + the test, benchmark and training tools and their oracles, and
#                          what the web build needs (wasm)
#   scripts/deps.sh wasm   main + Debian's emscripten, and the Debian source packages of pugixml
#                          and zlib unpacked into $FRETHAND_WASM_SOURCES (default
#                          /usr/local/src/frethand-wasm): the WebAssembly build compiles them
set -euo pipefail
group=${1:-main}

main_packages=(
  build-essential cmake
  libeigen3-dev libglm-dev          # the header-only core
  libpugixml-dev zlib1g-dev         # tab readers (frethand::io)
  nodejs npm                        # the viewer's bundle (esbuild, three.js from the npm registry)
)
wasm_packages=(
  emscripten dpkg-dev               # the WebAssembly build (scripts/build_wasm.sh); dpkg-source
)
test_packages=(
  pkg-config git
  doctest-dev libbenchmark-dev      # tests, benchmarks
  nlohmann-json3-dev blender        # export tests: glTF read back, Blender imports BVH and GLB
  clang-14 libclang-rt-14-dev clang-format  # fuzzers, sanitizer runtime, format check
  python3 python3-numpy python3-scipy python3-torch python3-matplotlib libopenblas0-pthread
  chromium fonts-liberation         # the viewer test and frethand render (headless, never downloaded)
  mono-mcs mono-runtime libmono-system-core4.0-cil  # the C# (Unity) binding check of the C ABI
)

case "$group" in
  main) packages=("${main_packages[@]}") ;;
  wasm) packages=("${main_packages[@]}" "${wasm_packages[@]}") ;;
  test) packages=("${main_packages[@]}" "${test_packages[@]}" "${wasm_packages[@]}") ;;
  *) echo "usage: scripts/deps.sh main|test|wasm" >&2; exit 2 ;;
esac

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

# The web build compiles pugixml and zlib itself (Debian ships them only as native libraries):
# their Debian source packages, through apt with a private source list so that the system's
# apt configuration stays as it is.
if [[ $group == wasm || $group == test ]]; then
  sources_dir=${FRETHAND_WASM_SOURCES:-/usr/local/src/frethand-wasm}
  if [[ ! -f $sources_dir/pugixml/src/pugixml.cpp || ! -f $sources_dir/zlib/inflate.c ]]; then
    echo "frethand: fetching the Debian sources of pugixml and zlib into $sources_dir"
    apt_dir=$(mktemp -d)
    mkdir -p "$apt_dir/lists/partial" "$sources_dir"
    echo "deb-src http://deb.debian.org/debian bookworm main" >"$apt_dir/sources.list"
    apt_options=(-o Dir::Etc::SourceList="$apt_dir/sources.list" -o Dir::Etc::SourceParts=/nonexistent
                 -o Dir::State::Lists="$apt_dir/lists" -o APT::Sandbox::User=root)
    as_root=()
    [[ $(id -u) -eq 0 ]] || as_root=(sudo)
    "${as_root[@]}" apt-get "${apt_options[@]}" update -qq
    (cd "$apt_dir" && "${as_root[@]}" apt-get "${apt_options[@]}" source -qq --download-only pugixml zlib)
    for name in pugixml zlib; do
      "${as_root[@]}" rm -rf "${sources_dir:?}/$name"
      "${as_root[@]}" dpkg-source --no-check -x "$apt_dir/${name}"_*.dsc "$sources_dir/$name" >/dev/null
    done
    "${as_root[@]}" rm -rf "$apt_dir" "$sources_dir"/*.orig.tar.*  # dpkg-source links them beside
  fi
fi
