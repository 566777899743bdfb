cmake_minimum_required(VERSION 3.16)
project(frethand VERSION 0.1.0 DESCRIPTION "Real-time fretting-hand synthesis from guitar tablature" LANGUAGES CXX)

# Sub-projects (add_subdirectory / FetchContent) get the library only; tests, benches and
# examples are on by default only when frethand is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FRETHAND_IS_TOP_LEVEL ON)
else()
  set(FRETHAND_IS_TOP_LEVEL OFF)
endif()

option(FRETHAND_BUILD_TESTS "Build the doctest suite" ${FRETHAND_IS_TOP_LEVEL})
option(FRETHAND_BUILD_BENCH "Build the Google Benchmark suite" ${FRETHAND_IS_TOP_LEVEL})
option(FRETHAND_BUILD_CLI "Build the frethand command-line tool and its browser viewer (needs FRETHAND_BUILD_IO)" ${FRETHAND_IS_TOP_LEVEL})
option(FRETHAND_BUILD_EXAMPLES "Build the example programs" ${FRETHAND_IS_TOP_LEVEL})
option(FRETHAND_BUILD_IO "Build the tab readers and exporters (frethand::io; needs pugixml, zlib)" ON)
option(FRETHAND_NATIVE "Compile our own targets for the build machine's CPU (-march=native: AVX2+FMA where present)" OFF)
option(FRETHAND_INSTALL "Generate the install and export rules" ON)
option(FRETHAND_BUILD_C_API "Build the C ABI libraries frethand::c_static and frethand::c_shared (c_api.h)" ON)
option(FRETHAND_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only; see tests/fuzz/run_all.sh)" OFF)

if(FRETHAND_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  # Build-tree contract: every executable lands in build/bin/.
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()

if(EMSCRIPTEN)
  include(cmake/FrethandWasm.cmake)
endif()
include(cmake/FrethandDependencies.cmake)
include(cmake/FrethandWarnings.cmake)

# ---- the header-only core: Eigen + GLM only ----
add_library(frethand INTERFACE)
add_library(frethand::frethand ALIAS frethand)
target_compile_features(frethand INTERFACE cxx_std_17)
# frethand/version.hpp is generated from the project version into the build tree.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/frethand/version.hpp @ONLY)
target_include_directories(frethand INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(frethand INTERFACE Eigen3::Eigen glm::glm)
# Same compiler and flags, same bits in every translation unit: cmake/FrethandFloatingPoint.cmake.
# Every target defined below (readers, C ABI, CLI, tests, benches, examples) is built with them.
include(cmake/FrethandFloatingPoint.cmake)
add_compile_options(${FRETHAND_EXACT_FP_OPTIONS})

if(FRETHAND_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FRETHAND_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Coverage instrumentation and sanitizers for everything the fuzzers reach.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FRETHAND_BUILD_IO)
  add_subdirectory(src/io)
endif()

if(FRETHAND_BUILD_C_API)
  add_subdirectory(src/c_api)
endif()

# The WebAssembly module and its npm package (web/), in an emscripten build only.
if(EMSCRIPTEN)
  add_subdirectory(web)
endif()

if(FRETHAND_BUILD_CLI AND FRETHAND_BUILD_IO)
  add_subdirectory(src/cli)
endif()

if(FRETHAND_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(FRETHAND_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(FRETHAND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FRETHAND_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(FRETHAND_INSTALL)
  include(cmake/FrethandInstall.cmake)
endif()
