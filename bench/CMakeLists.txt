# Google Benchmark suite of the neural runtime: build/bin/frethand_bench.
# Debian: libbenchmark-dev; the libtorch comparison needs libtorch-dev and is skipped without it.
find_package(benchmark REQUIRED)

add_executable(frethand_bench frethand_bench.cpp full_frame_bench.cpp)
target_link_libraries(frethand_bench PRIVATE frethand::frethand benchmark::benchmark)
target_compile_definitions(frethand_bench PRIVATE
  FRETHAND_BENCH_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/models"
  FRETHAND_SHIPPED_MODELS="${PROJECT_SOURCE_DIR}/weights_tool/models")
frethand_warnings(frethand_bench)

# The picking hand's frame against the fretting hand's full frame: build/bin/frethand_picking_bench.
add_executable(frethand_picking_bench picking_frame_bench.cpp)
target_link_libraries(frethand_picking_bench PRIVATE frethand::frethand benchmark::benchmark)
target_compile_definitions(frethand_picking_bench PRIVATE
  FRETHAND_SHIPPED_MODELS="${PROJECT_SOURCE_DIR}/weights_tool/models")
frethand_warnings(frethand_picking_bench)

option(FRETHAND_BENCH_TORCH "Compare with libtorch (Debian libtorch-dev) in frethand_bench" ON)
if(FRETHAND_BENCH_TORCH)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    target_link_libraries(frethand_bench PRIVATE ${TORCH_LIBRARIES})
    target_compile_definitions(frethand_bench PRIVATE FRETHAND_HAVE_TORCH)
  else()
    message(STATUS "frethand_bench: libtorch not found, the libtorch/* benchmarks are left out")
  endif()
endif()
