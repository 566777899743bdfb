# External oracles of the animation exporters (issue 7): Blender imports the BVH, the Khronos
# glTF-Validator (npm, pinned in ../gltf) checks .gltf and .glb. Both play a fixture tab through
# the CLI. Exit 77 = skipped: no blender, or no node / `npm ci` not run in tests/gltf.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET frethand_cli)
  set(tab ${CMAKE_CURRENT_SOURCE_DIR}/../fixtures/export/phrase.tab)
  add_test(NAME export_bvh_blender
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.py bvh
      --frethand $<TARGET_FILE:frethand_cli> --tab ${tab}
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/bvh)
  add_test(NAME export_gltf_validator
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.py gltf
      --frethand $<TARGET_FILE:frethand_cli> --tab ${tab}
      --workdir ${CMAKE_CURRENT_BINARY_DIR}/gltf
      --validator ${CMAKE_CURRENT_SOURCE_DIR}/../gltf/validate.mjs)
  set_tests_properties(export_bvh_blender export_gltf_validator
    PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
