# The `frethand` CLI: main.cpp dispatches to self-registering subcommands in cmd_*.cpp.
file(GLOB FRETHAND_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(frethand_cli main.cpp performance.cpp viewer_data.cpp http_server.cpp live_view.cpp
  ${FRETHAND_CLI_COMMANDS})
set_target_properties(frethand_cli PROPERTIES OUTPUT_NAME frethand)
find_package(Threads REQUIRED) # the viewer's server of `frethand live --view`
target_link_libraries(frethand_cli PRIVATE frethand::frethand frethand::io Threads::Threads)
frethand_warnings(frethand_cli)
# Where `frethand play/eval` look for the shipped default model: the source tree, else the
# install tree (share/frethand/models).
target_compile_definitions(frethand_cli PRIVATE
  FRETHAND_SOURCE_MODELS="${PROJECT_SOURCE_DIR}/weights_tool/models"
  FRETHAND_INSTALLED_MODELS="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/frethand/models")
# The browser viewer that `frethand view` serves and `frethand render` drives.
add_subdirectory(${PROJECT_SOURCE_DIR}/src/viewer ${PROJECT_BINARY_DIR}/src/viewer)
