# The WebAssembly module over the C ABI (include/frethand/c_api.h, src/c_api/) and the npm
# package around it, staged in <build>/npm (web/README.md). Emscripten builds only.
file(STRINGS ${PROJECT_SOURCE_DIR}/include/frethand/c_api.h exported_lines
     REGEX "^FRETHAND_C_EXPORT [^(]*[ *]frethand_[a-z0-9_]+\\(")
set(exports _malloc _free)
foreach(line IN LISTS exported_lines)
  string(REGEX REPLACE "^FRETHAND_C_EXPORT [^(]*[ *](frethand_[a-z0-9_]+)\\(.*" "_\\1" name "${line}")
  list(APPEND exports ${name})
endforeach()
list(JOIN exports "," exports)

set(npm_dir ${PROJECT_BINARY_DIR}/npm)
add_executable(frethand_wasm $<TARGET_OBJECTS:frethand_c_objects>)
target_link_libraries(frethand_wasm PRIVATE frethand::io)
set_target_properties(frethand_wasm PROPERTIES SUFFIX .mjs RUNTIME_OUTPUT_DIRECTORY ${npm_dir}
  LINKER_LANGUAGE CXX
  # emcc's JS optimizer needs Debian's node-acorn, which lives outside Node's default path.
  RULE_LAUNCH_LINK "${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs")
# An ES module factory that runs in browsers and workers; Node gets the .wasm bytes handed in by
# web/frethand.mjs, so the factory never fetches (emscripten 3.1.6's Node loader trips over
# Node 20's built-in fetch). Every C ABI function is exported, nothing else is bound.
target_link_options(frethand_wasm PRIVATE
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createFrethandModule -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=1 -sWASM_BIGINT=1 -sEXPORTED_FUNCTIONS=${exports}
  -sEXPORTED_RUNTIME_METHODS=FS,UTF8ToString,stringToUTF8,lengthBytesUTF8)

set(package_files package.json frethand.mjs frethand.d.ts README.md)
set(staged)
foreach(f IN LISTS package_files)
  add_custom_command(OUTPUT ${npm_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${npm_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND staged ${npm_dir}/${f})
endforeach()
add_custom_target(frethand_npm ALL DEPENDS ${staged} frethand_wasm)
