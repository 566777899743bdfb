#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan, FRETHAND_BUILD_FUZZERS) into build-fuzz/
# and runs each for SECONDS, seeded from our own test files; a crash, sanitizer report, leak,
# timeout or out-of-memory fails the script. Per-target logs, grown corpora and any crashing
# input land in fuzz-out/<target>/.
#
# usage: tests/fuzz/run_all.sh [SECONDS=45] [TARGET...]   (TARGET without the fuzz_ prefix)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-45}
shift || true
build=build-fuzz
shared=${FRETHAND_SHARED_DIR:-../shared}

cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFRETHAND_BUILD_FUZZERS=ON -DFRETHAND_BUILD_TESTS=OFF -DFRETHAND_BUILD_BENCH=OFF \
  -DFRETHAND_BUILD_EXAMPLES=OFF -DFRETHAND_INSTALL=OFF >/dev/null
mapfile -t targets < <(cmake --build "$build" --target help | sed -n 's/^\.\.\. \(fuzz_[a-z0-9_]*\).*/\1/p')
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"

# Seeds per target: files or folders (relative to the repository root). Add a line per target.
declare -A seeds=(
  [musicxml]="$shared/corpus/musicxml tests/fixtures/io/oracle/features.musicxml tests/fixtures/io/played/repeats_endings.musicxml tests/fixtures/io/played/dal_segno_coda.musicxml"
  [mxl]="tests/fixtures/io/oracle/features.mxl"
  [zip]="tests/fixtures/io/python_made.zip tests/fixtures/io/python_streamed.zip tests/fixtures/io/oracle/features.mxl $shared/corpus/guitarpro/gp"
  [ascii_tab]="tests/fixtures/io/ascii"
  [alphatex]="$shared/corpus/alphatex tests/fixtures/io/oracle/features.atex tests/fixtures/io/played/endings.atex tests/fixtures/io/played/dal_segno_segno_double_coda.atex"
  [jams]="$shared/corpus/guitarset tests/fixtures/io/jams"
  [notes_json]="tests/fixtures/io/notes_json"
  [midi]="tests/fixtures/io/midi"
  [read_score]="$shared/corpus/musicxml $shared/corpus/alphatex $shared/corpus/guitarset $shared/corpus/guitarpro tests/fixtures/io"
  [gp3to5]="$shared/corpus/guitarpro/gp3 $shared/corpus/guitarpro/gp4 $shared/corpus/guitarpro/gp5 tests/fixtures/io/played/dal_segno_al_fine.gp5 tests/fixtures/io/played/da_capo_al_coda.gp5"
  [gpx]="$shared/corpus/guitarpro/gpx"
  [gp7]="$shared/corpus/guitarpro/gp"
  [gpif]="gpif-from:$shared/corpus/guitarpro/gp tests/fixtures/io/played/simile.gpif tests/fixtures/io/played/repeats_jumps.gpif"
  [model_file]="tests/fixtures/nn"
)

seed() { # seed TARGET_DIR SPEC...
  local dir=$1
  shift
  for spec in "$@"; do
    if [[ $spec == gpif-from:* ]]; then # score.gpif pulled out of .gp archives
      python3 - "${spec#gpif-from:}" "$dir" <<'PY'
import pathlib, sys, zipfile
for gp in pathlib.Path(sys.argv[1]).glob("*.gp"):
    (pathlib.Path(sys.argv[2]) / (gp.stem + ".gpif")).write_bytes(zipfile.ZipFile(gp).read("Content/score.gpif"))
PY
    elif [[ -d $spec ]]; then
      find "$spec" -type f -size -1024k -exec cp {} "$dir"/ \;
    elif [[ -f $spec ]]; then
      cp "$spec" "$dir"/
    fi
  done
}

wanted=("$@")
failed=0
summary=()
for target in "${targets[@]}"; do
  name=${target#fuzz_}
  if ((${#wanted[@]})) && [[ ! " ${wanted[*]} " == *" $name "* ]]; then continue; fi
  out=fuzz-out/$name
  mkdir -p "$out/corpus"
  # shellcheck disable=SC2086
  seed "$out/corpus" ${seeds[$name]:-}
  echo "== $target: ${seconds}s, $(find "$out/corpus" -type f | wc -l) inputs to start from"
  status=0
  "$build/bin/$target" "$out/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -max_len=65536 -print_final_stats=1 -artifact_prefix="$out/" \
    >"$out/log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/log" | tail -1)
  if ((status != 0)); then
    failed=1
    summary+=("$(printf '%-12s FAILED after %s runs (exit %d): see %s/log' "$name" "${runs:-?}" "$status" "$out")")
    tail -30 "$out/log"
  else
    summary+=("$(printf '%-12s ok, %s runs in %ss, no findings' "$name" "${runs:-?}" "$seconds")")
  fi
done
printf '%s\n' "" "fuzzing summary:" "${summary[@]}"
exit "$failed"
