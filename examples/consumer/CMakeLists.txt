# A project that uses an installed frethand: configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.16)
project(frethand_consumer LANGUAGES CXX)

find_package(frethand 0.1 REQUIRED)

add_executable(frethand_consumer main.cpp)
target_link_libraries(frethand_consumer PRIVATE frethand::frethand)
