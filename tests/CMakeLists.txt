find_package(doctest REQUIRED)

# One doctest main shared by every test executable.
add_library(frethand_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(frethand_doctest_main PUBLIC doctest::doctest)

# FRETHAND_SHARED_DIR (the corpus), skipped tests, Python interpreters: testing.cmake.
include(${CMAKE_CURRENT_LIST_DIR}/testing.cmake)

# frethand_add_test(<area> <sources...> [CORPUS] [LIBS <targets...>]): one executable per area,
# registered with CTest. CORPUS: some of its cases read the corpus, the doctest suite "corpus"
# (corpus.hpp); they run as the CTest <area>_corpus (frethand_corpus_test), the others as <area>.
function(frethand_add_test area)
  cmake_parse_arguments(ARG "CORPUS" "" "LIBS" ${ARGN})
  set(target frethand_test_${area})
  add_executable(${target} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${target} PRIVATE frethand::frethand frethand_doctest_main ${ARG_LIBS})
  target_compile_definitions(${target} PRIVATE
    FRETHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FRETHAND_SHARED_DIR="${FRETHAND_SHARED_DIR}"
    FRETHAND_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  frethand_warnings(${target})
  if(ARG_CORPUS)
    add_test(NAME ${area} COMMAND ${target} --test-suite-exclude=corpus)
    frethand_corpus_test(${area}_corpus $<TARGET_FILE:${target}> --test-suite=corpus)
  else()
    add_test(NAME ${area} COMMAND ${target})
  endif()
endfunction()

frethand_add_test(kinematics rotation_test.cpp fretboard_test.cpp hand_test.cpp ik_test.cpp)
# The umbrella header alone, and the generated version macros against the project version.
frethand_add_test(umbrella umbrella_test.cpp)
target_compile_definitions(frethand_test_umbrella PRIVATE FRETHAND_EXPECTED_VERSION="${PROJECT_VERSION}")
frethand_add_test(nn nn_layers_test.cpp nn_model_test.cpp nn_alloc_test.cpp)
# The same suite on the portable and AVX2 kernels (nn/kernels.hpp; `nn` runs the best set of the
# CPU): each set keeps PyTorch parity on its own. A set the CPU lacks falls back with a warning.
foreach(isa portable avx2)
  add_test(NAME nn_${isa} COMMAND frethand_test_nn)
  set_tests_properties(nn_${isa} PROPERTIES ENVIRONMENT FRETHAND_KERNELS=${isa})
endforeach()
# Training data: repertoire, capture noise, clean-up, take files, scale MusicXML.
if(TARGET frethand_io)
  frethand_add_test(performer_data performer_data_test.cpp LIBS frethand::io)
  if(TARGET frethand_cli)
    # A small `frethand takes` data set, loaded and re-derived with numpy alone.
    frethand_python(numpy_python numpy)
    if(numpy_python)
      add_test(NAME performer_data_takes COMMAND sh -c
        "rm -rf takes_check && $<TARGET_FILE:frethand_cli> takes --out takes_check --scale 0.05 --max-takes 6 && ${numpy_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_takes.py takes_check")
      set_tests_properties(performer_data_takes PROPERTIES TIMEOUT 900)
    else()
      frethand_skipped_test(performer_data_takes "${numpy_python_MISSING}")
    endif()
    # The Table 4 scale files read the same in frethand and alphaTab (skipped without node_modules).
    frethand_python_test(performer_data_scales_alphatab
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/alphatab/compare.py --frethand $<TARGET_FILE:frethand_cli>
        --group musicxml ${PROJECT_SOURCE_DIR}/examples/tabs/scales)
  endif()
endif()
if(TARGET frethand_io)
  # Reader tests see src/io's private headers (zip.hpp, formats.hpp).
  frethand_add_test(io io_zip_test.cpp io_ascii_tab_test.cpp io_jams_test.cpp
    io_musicxml_alphatex_test.cpp io_notes_json_test.cpp io_midi_test.cpp played_order_test.cpp
    CORPUS
    LIBS frethand::io)
  target_include_directories(frethand_test_io PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
  frethand_add_test(io_guitarpro io_guitarpro_test.cpp CORPUS LIBS frethand::io)
  target_include_directories(frethand_test_io_guitarpro PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
  add_subdirectory(alphatab)
endif()
if(TARGET frethand_io)
  frethand_add_test(performer performer_test.cpp CORPUS LIBS frethand::io)
  # The picking hand: guitar body, right hand, pluck metric, picking performer.
  frethand_add_test(picking picking_test.cpp CORPUS LIBS frethand::io)
  if(TARGET frethand_cli)
    # `frethand eval --picking`: the pluck block of the JSON (a Table 4 scale, every note plucked
    # by the fingers within a frame).
    add_test(NAME picking_cli COMMAND frethand_cli eval
      ${PROJECT_SOURCE_DIR}/examples/tabs/scales/E_major.musicxml --performer procedural
      --picking fingers --json)
    set_tests_properties(picking_cli PROPERTIES PASS_REGULAR_EXPRESSION
      "\"pluck\":{\"mode\":\"fingers\",\"precision\":1\\.000000,\"recall\":1\\.000000,\"f1\":1\\.000000,\"timing_p90_ms\":[0-9.]+,\"plucks\":29,")
  endif()
endif()
# Strings and frets for pitch-only notes (plan/string_assignment.hpp); on the corpus tabs placed
# again from their pitches: agreement with their own tab, playability, F1 after IK.
frethand_add_test(string_assignment string_assignment_test.cpp)
if(TARGET frethand_cli)
  frethand_python_test(string_assignment_corpus CORPUS
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/string_assignment_corpus.py
      --frethand $<TARGET_FILE:frethand_cli>
      ${FRETHAND_CORPUS_DIR}/guitarpro ${FRETHAND_CORPUS_DIR}/musicxml)
  set_tests_properties(string_assignment_corpus PROPERTIES TIMEOUT 600)
endif()
# The tab writers read back by our readers (io/tab_writer.hpp; alphaTab: tests/alphatab).
if(TARGET frethand_io)
  frethand_add_test(tab_writer tab_writer_test.cpp LIBS frethand::io)
  target_include_directories(frethand_test_tab_writer PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
endif()
if(TARGET frethand_io)
  # Exporters: glTF read back with nlohmann-json (an independent parser), BVH checks.
  find_package(nlohmann_json 3 REQUIRED)
  frethand_add_test(export export_test.cpp LIBS frethand::io nlohmann_json::nlohmann_json)
  add_subdirectory(export)
endif()
# weights_tool: Python twins (FK, goals, F1) vs the library, shipped models vs PyTorch;
# a smoke training of a few steps with PyTorch (Debian's python3-torch).
frethand_add_test(weights_tool weights_tool_test.cpp)
if(TARGET frethand_cli)
  frethand_python_test(weights_tool_smoke MODULES torch numpy matplotlib
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND -m weights_tool train weights_tool/configs/tiny.json
      --out ${PROJECT_BINARY_DIR}/weights_tool_smoke --data ${PROJECT_BINARY_DIR}/weights_tool_smoke/data
      --cli $<TARGET_FILE:frethand_cli>)
  set_tests_properties(weights_tool_smoke PROPERTIES TIMEOUT 120)
  # The same on `frethand takes` data (capture noise + clean-up, docs/take_format.md).
  frethand_python_test(weights_tool_smoke_takes MODULES torch numpy matplotlib
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND -m weights_tool train weights_tool/configs/tiny_takes.json
      --out ${PROJECT_BINARY_DIR}/weights_tool_smoke_takes
      --data ${PROJECT_BINARY_DIR}/weights_tool_smoke_takes/data --cli $<TARGET_FILE:frethand_cli>)
  set_tests_properties(weights_tool_smoke_takes PROPERTIES TIMEOUT 180)
  # Two data-parallel processes (torchrun) train as one process on the same global batch, and
  # only rank 0 writes. It takes two cores: `ctest -j` runs nothing beside it (under the sanitizers,
  # sharing the cores with other tests ran it past its time limit).
  frethand_python_test(weights_tool_ddp MODULES torch numpy matplotlib
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/weights_tool/ddp_test.py --cli $<TARGET_FILE:frethand_cli>
      --work ${PROJECT_BINARY_DIR}/weights_tool_ddp)
  set_tests_properties(weights_tool_ddp PROPERTIES TIMEOUT 300 PROCESSORS 2)
  # Fresh takes renew the training pool gradually; their scheduled-sampling buffers start as the
  # model's own rollout.
  frethand_python_test(weights_tool_history MODULES torch numpy
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/weights_tool/history_test.py --cli $<TARGET_FILE:frethand_cli>
      --work ${PROJECT_BINARY_DIR}/weights_tool_history)
  set_tests_properties(weights_tool_history PROPERTIES TIMEOUT 180)
endif()
if(TARGET frethand_cli)
  # weights_tool's copy of the C++ constants is what `frethand constants --json` prints now; a
  # model whose output is not finite stops `frethand eval` / `play` with one line, exit 2; a song
  # with repeats is played and evaluated for its whole played length; `frethand live` streams;
  # a capo's frets are pressed from the capo; `frethand play` writes both hands unless --hands left.
  foreach(check constants network_failure played_length live capo hands)
    frethand_python_test(cli_${check}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract_test.py ${check}
        --frethand $<TARGET_FILE:frethand_cli> --root ${PROJECT_SOURCE_DIR})
  endforeach()
  # The MIDI reader against the notes and errors make_midi.py wrote its fixtures with, and tabs of
  # every format written as MIDI, read back with the same pitches and times; the MIDI files of a
  # song and of a scale played with IK at F1 >= 0.95.
  set(io_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/io)
  frethand_python_test(io_midi
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/midi_test.py --frethand $<TARGET_FILE:frethand_cli>
      --fixtures ${io_fixtures}/midi ${io_fixtures}/oracle/features.musicxml
      ${io_fixtures}/oracle/features.atex ${io_fixtures}/played/dal_segno_al_fine.gp5
      ${io_fixtures}/played/endings.gp4 ${io_fixtures}/notes_json/two_tracks.notes.json
      ${io_fixtures}/jams/parallel_arrays.jams --play ${PROJECT_SOURCE_DIR}/examples/tabs/demo.txt
      --play ${PROJECT_SOURCE_DIR}/examples/tabs/scales/Eb_major.musicxml)
  # `frethand takes --split / --variants / --no-capture` write what they say (index.json, files).
  frethand_python_test(cli_takes_options MODULES numpy
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract_test.py takes_options
      --frethand $<TARGET_FILE:frethand_cli> --root ${PROJECT_SOURCE_DIR})
endif()
if(TARGET frethand_c_example AND TARGET frethand_io)
  # C ABI: the C example (static) against the C++ API, the shared library by dlopen.
  frethand_add_test(c_api c_api_test.cpp CORPUS LIBS frethand::c_static frethand::io ${CMAKE_DL_LIBS})
  target_compile_definitions(frethand_test_c_api PRIVATE
    FRETHAND_C_EXAMPLE="$<TARGET_FILE:frethand_c_example>"
    FRETHAND_C_SHARED_LIB="$<TARGET_FILE:frethand_c_shared>"
    FRETHAND_VERSION_STRING="${PROJECT_VERSION}")
  add_dependencies(frethand_test_c_api frethand_c_example frethand_c_shared)
  # The Unity binding (examples/unity/Frethand.cs) under Mono against the C example's CSV of a
  # corpus tab. Not in sanitizer builds: an ASan-instrumented libfrethand_c.so cannot load into
  # mono.
  find_program(FRETHAND_MCS mcs)
  find_program(FRETHAND_MONO mono)
  if(CMAKE_CXX_FLAGS MATCHES "sanitize")
    frethand_skipped_test(c_api_csharp
      "a sanitizer-instrumented libfrethand_c.so cannot be loaded into mono")
  elseif(NOT FRETHAND_MCS OR NOT FRETHAND_MONO)
    frethand_skipped_test(c_api_csharp
      "needs Mono's mcs and mono (apt-get install mono-mcs mono-runtime)")
  else()
    set(smoke ${PROJECT_BINARY_DIR}/bin/FrethandSmoke.exe)
    set(cs_sources ${PROJECT_SOURCE_DIR}/examples/unity/Frethand.cs
      ${CMAKE_CURRENT_SOURCE_DIR}/c_api_csharp/FrethandSmoke.cs)
    add_custom_command(OUTPUT ${smoke} DEPENDS ${cs_sources}
      COMMAND ${FRETHAND_MCS} -nologo -warnaserror -out:${smoke} ${cs_sources})
    add_custom_target(frethand_csharp_smoke ALL DEPENDS ${smoke})
    set(model ${PROJECT_SOURCE_DIR}/bench/models/reference_baseline.fhm)
    set(tab ${FRETHAND_CORPUS_DIR}/guitarpro/gp5/chords.gp5)
    frethand_corpus_test(c_api_csharp sh -c "\"$0\" --model \"$1\" \"$2\" > \"$3\" && \"$4\" \"$5\" \"$1\" \"$2\" \"$3\""
      $<TARGET_FILE:frethand_c_example> ${model} ${tab} ${PROJECT_BINARY_DIR}/c_api_csharp.csv
      ${FRETHAND_MONO} ${smoke})
    set_tests_properties(c_api_csharp PROPERTIES
      ENVIRONMENT "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:frethand_c_shared>")
  endif()
endif()
# Browser viewer: src/viewer/tests.cmake.
include(${PROJECT_SOURCE_DIR}/src/viewer/tests.cmake)
# The WebAssembly build, its npm package and example page: web/tests.cmake.
include(${PROJECT_SOURCE_DIR}/web/tests.cmake)
# The streaming runtime with the shipped models. The hour-long run is labelled `long`: the
# sanitizer build of CI leaves it out (`ctest -LE long`), the Release suite runs it.
frethand_add_test(synthesizer synthesizer_test.cpp)
set_tests_properties(synthesizer PROPERTIES LABELS long)
# The live fingering planner and the synthesizer's live notes (plan/live_fingering.hpp); with
# the readers, pitch-only live notes also on the example tabs.
if(TARGET frethand_io)
  frethand_add_test(live_fingering live_fingering_test.cpp LIBS frethand::io)
  target_compile_definitions(frethand_test_live_fingering PRIVATE FRETHAND_TEST_HAS_IO)
else()
  frethand_add_test(live_fingering live_fingering_test.cpp)
endif()
# Synthesizers over one shared Model on threads of their own and on a HandPool (1-3 threads),
# frames bit-identical to each hand stepped alone.
# Labelled `threads`: CI runs it again under ThreadSanitizer (`ctest -L threads`).
if(TARGET frethand_io)
  find_package(Threads REQUIRED)
  frethand_add_test(threads threads_test.cpp LIBS frethand::io Threads::Threads)
  set_tests_properties(threads PROPERTIES LABELS threads)
endif()
# Realism statistics (include/frethand/eval/realism.hpp) against scipy and the realism reference's
# answers in tests/fixtures (make_realism_fixture.py); live against the reference when ../shared
# has it (exit 77: skipped) and a python3 with numpy and scipy.
frethand_add_test(realism realism_test.cpp)
if(TARGET frethand_cli)
  frethand_python_test(realism_reference MODULES numpy scipy.signal
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/realism_reference_test.py --frethand $<TARGET_FILE:frethand_cli>
      --reference ${FRETHAND_SHARED_DIR}/notes/realism_reference.py
      --work ${CMAKE_CURRENT_BINARY_DIR}/realism_reference)
  set_tests_properties(realism_reference PROPERTIES TIMEOUT 300)
endif()
