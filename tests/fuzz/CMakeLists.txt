# libFuzzer targets (FRETHAND_BUILD_FUZZERS, clang only; tests/fuzz/run_all.sh configures and
# runs them). The top CMakeLists.txt compiles everything with -fsanitize=fuzzer-no-link plus
# ASan/UBSan when the option is on, so the readers are coverage-instrumented.
#
# frethand_add_fuzzer(<name> <sources...> [LIBS <targets...>] [DEFINES <defs...>]) builds
# bin/fuzz_<name>; run_all.sh runs every bin/fuzz_* and seeds it from tests/fuzz/seeds.txt.
function(frethand_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;DEFINES" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  frethand_warnings(${target})
endfunction()

# The neural runtime's model file loader.
frethand_add_fuzzer(model_file fuzz_model_file.cpp LIBS frethand::frethand)

if(TARGET frethand_io)
  # The reader fuzzers reach the private headers of src/io (formats.hpp, zip.hpp, gpif.hpp).
  include_directories(${PROJECT_SOURCE_DIR}/src/io)
  foreach(reader musicxml mxl ascii_tab alphatex jams notes_json midi)
    frethand_add_fuzzer(${reader} fuzz_reader.cpp LIBS frethand::io
      DEFINES FUZZ_READER=read_${reader} FUZZ_PATH="fuzz.${reader}")
  endforeach()
  frethand_add_fuzzer(zip fuzz_zip.cpp LIBS frethand::io)
  frethand_add_fuzzer(read_score fuzz_read_score.cpp LIBS frethand::io)
  frethand_add_fuzzer(gp3to5 fuzz_gp3to5.cpp LIBS frethand::io)
  frethand_add_fuzzer(gpx fuzz_gpx.cpp LIBS frethand::io)
  frethand_add_fuzzer(gp7 fuzz_gp7.cpp LIBS frethand::io)
  frethand_add_fuzzer(gpif fuzz_gpif.cpp LIBS frethand::io)
endif()
