# CTest `viewer` (included by tests/CMakeLists.txt, where CTest is on): Playwright + Debian
# chromium over `frethand view` and `frethand render` (test/viewer_test.mjs) on a corpus tab;
# skipped (exit 77) without node, chromium, node_modules in src/viewer or the corpus.
find_program(FRETHAND_NODE node)
if(TARGET frethand_cli AND NOT FRETHAND_NODE)
  frethand_skipped_test(viewer "needs Node.js (apt-get install nodejs) and `npm ci` in src/viewer")
elseif(TARGET frethand_cli)
  frethand_corpus_test(viewer ${FRETHAND_NODE} ${CMAKE_CURRENT_LIST_DIR}/test/viewer_test.mjs
    --frethand $<TARGET_FILE:frethand_cli>
    --tab ${FRETHAND_CORPUS_DIR}/guitarpro/gpx/Fingering.gpx
    --workdir ${PROJECT_BINARY_DIR}/viewer_test)
  set_tests_properties(viewer PROPERTIES TIMEOUT 300)
endif()

# `frethand live --view`: the frames drawn as they are computed (test/live_view_test.mjs).
if(TARGET frethand_cli AND NOT FRETHAND_NODE)
  frethand_skipped_test(viewer_live "needs Node.js (apt-get install nodejs) and `npm ci` in src/viewer")
elseif(TARGET frethand_cli)
  add_test(NAME viewer_live COMMAND ${FRETHAND_NODE} ${CMAKE_CURRENT_LIST_DIR}/test/live_view_test.mjs
    --frethand $<TARGET_FILE:frethand_cli> --root ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_live PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# Without a browser, `frethand render` says which Debian package to install.
if(TARGET frethand_cli)
  add_test(NAME render_names_missing_browser
    COMMAND ${CMAKE_COMMAND} -E env FRETHAND_CHROMIUM=${PROJECT_BINARY_DIR}/no-such-browser
      $<TARGET_FILE:frethand_cli> render ${PROJECT_SOURCE_DIR}/examples/tabs/demo.txt --at 1.0
      -o ${PROJECT_BINARY_DIR}/render_without_browser)
  set_tests_properties(render_names_missing_browser PROPERTIES
    PASS_REGULAR_EXPRESSION "no browser at .*no-such-browser: install Debian's chromium \\(sudo apt-get install chromium")
endif()
