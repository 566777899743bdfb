# alphaTab oracle comparison: compare.py, the notes in written order, one CTest per format group,
# alphatab_<group> over our oracle and played-order fixtures and alphatab_<group>_corpus over the
# shared corpus; compare_played.py, the notes as played through repeats and jumps against
# alphaTab's MIDI generator, alphatab_played (fixtures) and alphatab_played_corpus. Skipped (exit
# 77) without node or node_modules (`npm ci` here installs them), the _corpus ones also without
# the corpus.
if(TARGET frethand_cli)
  set(fixtures ${CMAKE_CURRENT_SOURCE_DIR}/../fixtures/io)
  foreach(group musicxml alphatex gp)
    frethand_python_test(alphatab_${group}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare.py --frethand $<TARGET_FILE:frethand_cli>
        --group ${group} ${fixtures}/oracle ${fixtures}/played)
    frethand_python_test(alphatab_${group}_corpus CORPUS
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare.py --frethand $<TARGET_FILE:frethand_cli>
        --group ${group} ${FRETHAND_CORPUS_DIR})
    set_tests_properties(alphatab_${group} alphatab_${group}_corpus PROPERTIES TIMEOUT 600)
  endforeach()
  # Files given with --corpus are compared only where alphaTab plays their bars out of written
  # order.
  frethand_python_test(alphatab_played
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_played.py --frethand $<TARGET_FILE:frethand_cli>
      --fixtures ${fixtures}/played --corpus ${fixtures}/oracle)
  frethand_python_test(alphatab_played_corpus CORPUS
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_played.py --frethand $<TARGET_FILE:frethand_cli>
      --corpus ${FRETHAND_CORPUS_DIR})
  set_tests_properties(alphatab_played alphatab_played_corpus PROPERTIES TIMEOUT 600)
  # `frethand tab` written back: MusicXML, alphaTex and ASCII tab read again by our readers and
  # (not ASCII) by alphaTab with the same notes; our fixtures, then the corpus.
  frethand_python_test(tab_roundtrip
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tab_roundtrip.py --frethand $<TARGET_FILE:frethand_cli>
      ${fixtures}/oracle ${fixtures}/played ${fixtures}/guitarpro ${fixtures}/ascii
      ${fixtures}/midi ${fixtures}/notes_json)
  frethand_python_test(tab_roundtrip_corpus CORPUS
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tab_roundtrip.py --frethand $<TARGET_FILE:frethand_cli>
      ${FRETHAND_CORPUS_DIR})
  set_tests_properties(tab_roundtrip tab_roundtrip_corpus PROPERTIES TIMEOUT 600)
  # The CLI's bad-input contract (exit 2, one FILE:LINE:COL / FILE: offset N line), no alphaTab:
  # our fixtures, then the corpus.
  frethand_python_test(io_cli
    COMMAND ${PROJECT_SOURCE_DIR}/tests/io_cli_test.py --frethand $<TARGET_FILE:frethand_cli>
      ${fixtures})
  frethand_python_test(io_cli_corpus CORPUS
    COMMAND ${PROJECT_SOURCE_DIR}/tests/io_cli_test.py --frethand $<TARGET_FILE:frethand_cli>
      ${FRETHAND_CORPUS_DIR})
  set_tests_properties(io_cli io_cli_corpus PROPERTIES TIMEOUT 600)
endif()
