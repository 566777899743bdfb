# frethand::io — tab readers (one source file per format, see formats.hpp). Optional so that the
# core target stays Eigen + GLM only. Sources are globbed so that each format's owner adds or
# replaces a file without editing this list.
# The WebAssembly build brings its own (cmake/FrethandWasm.cmake).
if(NOT TARGET pugixml::pugixml)
  find_package(pugixml REQUIRED)
endif()
if(NOT TARGET ZLIB::ZLIB)
  find_package(ZLIB REQUIRED)
endif()

file(GLOB FRETHAND_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(frethand_io STATIC ${FRETHAND_IO_SOURCES})
add_library(frethand::io ALIAS frethand_io)
set_target_properties(frethand_io PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME io)
target_link_libraries(frethand_io PUBLIC frethand::frethand PRIVATE pugixml::pugixml ZLIB::ZLIB)
# The private headers (formats.hpp, zip.hpp, errors.hpp) are for the readers, tests and fuzzers.
target_include_directories(frethand_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
frethand_warnings(frethand_io)
