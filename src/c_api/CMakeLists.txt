# The C ABI (include/frethand/c_api.h). One set of objects, position-independent and
# with the C++ inside hidden, goes into a static library for linking into engine plugins
# (libfrethand_c.a, frethand::c_static) and a shared one (libfrethand_c.so, frethand::c_shared).
file(STRINGS ${PROJECT_SOURCE_DIR}/include/frethand/c_api.h abi_line
     REGEX "^#define FRETHAND_C_ABI_VERSION [0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" FRETHAND_C_ABI_VERSION "${abi_line}")

add_library(frethand_c_objects OBJECT c_api.cpp)
set_target_properties(frethand_c_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(frethand_c_objects PRIVATE frethand::frethand)
target_compile_definitions(frethand_c_objects PRIVATE FRETHAND_C_BUILDING
  FRETHAND_VERSION_STRING="${PROJECT_VERSION}")
if(TARGET frethand_io)
  target_link_libraries(frethand_c_objects PRIVATE frethand::io)
  target_compile_definitions(frethand_c_objects PRIVATE FRETHAND_C_HAS_IO)
endif()
frethand_warnings(frethand_c_objects)

set(c_include $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(frethand_c_static STATIC $<TARGET_OBJECTS:frethand_c_objects>)
add_library(frethand::c_static ALIAS frethand_c_static)
set_target_properties(frethand_c_static PROPERTIES OUTPUT_NAME frethand_c EXPORT_NAME c_static
  POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE CXX)
target_include_directories(frethand_c_static PUBLIC ${c_include})

# WebAssembly has no shared libraries: the module (web/) links the objects itself.
if(NOT EMSCRIPTEN)
  add_library(frethand_c_shared SHARED $<TARGET_OBJECTS:frethand_c_objects>)
  add_library(frethand::c_shared ALIAS frethand_c_shared)
  # Same base name as the static library (.so vs .a); on Windows the DLL's import library would
  # collide with the static .lib, so it gets its own name there.
  set_target_properties(frethand_c_shared PROPERTIES OUTPUT_NAME frethand_c EXPORT_NAME c_shared
    ARCHIVE_OUTPUT_NAME frethand_c_dll LINKER_LANGUAGE CXX
    VERSION ${PROJECT_VERSION} SOVERSION ${FRETHAND_C_ABI_VERSION})
  target_include_directories(frethand_c_shared PUBLIC ${c_include})
  target_compile_definitions(frethand_c_shared INTERFACE FRETHAND_C_DLL)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE AND NOT WIN32)
    # Export the C functions only, not the symbols of the static readers linked in.
    target_link_options(frethand_c_shared PRIVATE -Wl,--exclude-libs,ALL)
  endif()
endif()

if(TARGET frethand_io)
  target_link_libraries(frethand_c_static PRIVATE frethand::io)
  if(TARGET frethand_c_shared)
    target_link_libraries(frethand_c_shared PRIVATE frethand::io)
  endif()
endif()

set(FRETHAND_EXTRA_EXPORTS ${FRETHAND_EXTRA_EXPORTS} frethand_c_static frethand_c_shared PARENT_SCOPE)
