# A project that uses an installed frethand: configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.16)
project(frethand_consumer LANGUAGES C CXX) # C for the C ABI check, CXX links the static one

find_package(frethand 0.1 REQUIRED)

add_executable(frethand_consumer main.cpp)
target_link_libraries(frethand_consumer PRIVATE frethand::frethand)

# The C ABI (c_api.h): the same C99 program on the static and on the shared library.
foreach(kind static shared)
  add_executable(frethand_c_consumer_${kind} c_consumer.c)
  set_target_properties(frethand_c_consumer_${kind} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
  target_link_libraries(frethand_c_consumer_${kind} PRIVATE frethand::c_${kind})
endforeach()
