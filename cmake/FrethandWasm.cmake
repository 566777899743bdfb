# The WebAssembly build (emcmake cmake; scripts/build_wasm.sh): Debian's emscripten 3.1.6 with
# the dependencies from Debian as well. The emscripten toolchain looks only inside its sysroot,
# so the header-only Eigen and GLM are named here, each through a folder that holds it alone
# (all of /usr/include would shadow the sysroot's C library), and pugixml and zlib, which Debian
# ships only as native libraries, are compiled from Debian's source packages, unpacked by
# `scripts/deps.sh wasm` into FRETHAND_WASM_SOURCES.
set(FRETHAND_WASM_SOURCES /usr/local/src/frethand-wasm CACHE PATH
  "Debian source packages of pugixml and zlib, unpacked (scripts/deps.sh wasm)")
set(pugixml_dir ${FRETHAND_WASM_SOURCES}/pugixml/src)
set(zlib_dir ${FRETHAND_WASM_SOURCES}/zlib)
if(NOT EXISTS ${pugixml_dir}/pugixml.cpp OR NOT EXISTS ${zlib_dir}/inflate.c)
  message(FATAL_ERROR "no pugixml/src/pugixml.cpp and zlib/inflate.c in ${FRETHAND_WASM_SOURCES}: run scripts/deps.sh wasm")
endif()

set(wasm_include ${PROJECT_BINARY_DIR}/wasm-include)
file(MAKE_DIRECTORY ${wasm_include})
file(CREATE_LINK /usr/include/glm ${wasm_include}/glm SYMBOLIC)
# Eigen 3.4 includes the MMX header <mmintrin.h>, which emscripten's SSE emulation lacks; Eigen
# uses nothing from it.
file(WRITE ${wasm_include}/mmintrin.h
  "// Stands in for MMX, which WebAssembly lacks and Eigen's SSE code does not use.\n#pragma once\n")

add_library(Eigen3::Eigen INTERFACE IMPORTED)
set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include/eigen3)
add_library(glm::glm INTERFACE IMPORTED)
set_target_properties(glm::glm PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${wasm_include})

add_library(frethand_wasm_pugixml STATIC ${pugixml_dir}/pugixml.cpp)
target_include_directories(frethand_wasm_pugixml SYSTEM PUBLIC ${pugixml_dir})
add_library(pugixml::pugixml ALIAS frethand_wasm_pugixml)
# The inflating half of zlib: the readers only unpack zip entries.
set(zlib_sources adler32.c crc32.c inffast.c inflate.c inftrees.c zutil.c)
list(TRANSFORM zlib_sources PREPEND ${zlib_dir}/)
enable_language(C)
add_library(frethand_wasm_zlib STATIC ${zlib_sources})
target_include_directories(frethand_wasm_zlib SYSTEM PUBLIC ${zlib_dir})
add_library(ZLIB::ZLIB ALIAS frethand_wasm_zlib)

# Every target: WebAssembly SIMD. Eigen vectorises only for x86 (SSE) here, which emscripten
# translates to WebAssembly SIMD, but Eigen 3.4's SSE code has x86 inline assembly for GCC older
# than 6.3 (pmin/pmax) and for GCC 6 and newer (GEBP register hints), and clang poses as GCC 4.2:
# GCC "5.13" is in neither range, so Eigen takes its intrinsics path throughout.
# C++ exceptions are caught (the readers' ParseError becomes a status in the C ABI).
add_compile_options(-msimd128 -msse4.1 -fgnuc-version=5.13 -fexceptions)
add_link_options(-fexceptions)
