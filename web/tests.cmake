# CTests of the WebAssembly build (label wasm; included by tests/CMakeLists.txt): web/test/*.mjs
# run the module that scripts/build_wasm.sh builds into FRETHAND_WASM_DIR against the native CLI,
# install its npm package offline, and drive the example page (examples/web) in Debian's
# chromium. Skipped without emscripten (then no web build can exist) or node.
set(FRETHAND_WASM_DIR ${PROJECT_SOURCE_DIR}/build-wasm CACHE PATH
  "The WebAssembly build (scripts/build_wasm.sh) that the wasm tests run")
find_program(FRETHAND_EMCC emcc)
find_program(FRETHAND_NODE node)
set(wasm_tests wasm_native wasm_npm wasm_page)
if(NOT TARGET frethand_cli)
  return()
elseif(NOT FRETHAND_EMCC OR NOT FRETHAND_NODE)
  foreach(name IN LISTS wasm_tests)
    frethand_skipped_test(${name} "needs emscripten and node (scripts/deps.sh wasm), then scripts/build_wasm.sh")
  endforeach()
  return()
endif()

set(web_test ${PROJECT_SOURCE_DIR}/web/test)
set(model ${PROJECT_SOURCE_DIR}/weights_tool/models/baseline.fhm)
# The module computes what a default (SSE2) native build computes, bit for bit: the same
# four-lane packets without fused multiply-adds. A build for AVX or FMA (-march=x86-64-v3 and the
# like) sums in wider packets and fuses, so its network rounds differently, and the Baseline's
# history carries that from frame to frame: compared with it there is no equality to test.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("
#if defined(__AVX__) || defined(__FMA__)
#error wider packets or fused multiply-adds
#endif
int main() { return 0; }" FRETHAND_NATIVE_ROUNDS_AS_WASM)
if(FRETHAND_NATIVE_ROUNDS_AS_WASM)
  # A Guitar Pro 5 file, MusicXML with TAB staves and alphaTex from the corpus (each skipped
  # without it), and a repository fixture that is always there.
  add_test(NAME wasm_native COMMAND ${FRETHAND_NODE} ${web_test}/wasm_vs_native.mjs
    --frethand $<TARGET_FILE:frethand_cli> --module ${FRETHAND_WASM_DIR}/npm/frethand.mjs
    --model ${model} --corpus ${FRETHAND_CORPUS_DIR} --workdir ${PROJECT_BINARY_DIR}/wasm_native
    ${FRETHAND_CORPUS_DIR}/guitarpro/gp5/fingering.gp5 ${FRETHAND_CORPUS_DIR}/musicxml/71e-TabStaves.xml
    ${FRETHAND_CORPUS_DIR}/alphatex/notation-legend-formatted.atex
    ${PROJECT_SOURCE_DIR}/examples/tabs/demo.txt)
  # The native side runs the portable kernels: at run time the CLI would pick AVX2 or AVX-512
  # ones (nn/kernels.hpp), which sum in wider packets and fuse.
  set_tests_properties(wasm_native PROPERTIES LABELS wasm TIMEOUT 900
    ENVIRONMENT FRETHAND_KERNELS=portable)
else()
  frethand_skipped_test(wasm_native "the native build uses AVX or FMA (CMAKE_CXX_FLAGS), which rounds differently from the WebAssembly module; a default build is compared")
endif()
add_test(NAME wasm_npm COMMAND ${FRETHAND_NODE} ${web_test}/npm_package.mjs
  --package ${FRETHAND_WASM_DIR}/npm --model ${model}
  --tab ${PROJECT_SOURCE_DIR}/examples/tabs/demo.txt --workdir ${PROJECT_BINARY_DIR}/wasm_npm)
set_tests_properties(wasm_npm PROPERTIES LABELS wasm TIMEOUT 900)
# The example page: a corpus Guitar Pro file, or a repository fixture without the corpus; the
# native frame time comes from the C example of the same build (--time).
if(TARGET frethand_c_example)
  add_test(NAME wasm_page COMMAND ${FRETHAND_NODE} ${PROJECT_SOURCE_DIR}/examples/web/test/page_test.mjs
    --frethand $<TARGET_FILE:frethand_cli> --c-example $<TARGET_FILE:frethand_c_example>
    --npm ${FRETHAND_WASM_DIR}/npm --tab ${FRETHAND_CORPUS_DIR}/guitarpro/gpx/Fingering.gpx
    --fallback ${PROJECT_SOURCE_DIR}/examples/tabs/scales/G_major.musicxml
    --workdir ${PROJECT_BINARY_DIR}/wasm_page)
  set_tests_properties(wasm_page PROPERTIES LABELS wasm TIMEOUT 600 SKIP_RETURN_CODE 77)
else()
  frethand_skipped_test(wasm_page "needs the C example (FRETHAND_BUILD_EXAMPLES) for the native frame time")
endif()
