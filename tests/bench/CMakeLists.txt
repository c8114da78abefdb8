find_package(benchmark REQUIRED)
# ramus_add_benchmark(NAME SOURCES...): a Google Benchmark program; scripts/bench runs them all.
function(ramus_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ramus_core ramus_warnings benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE RAMUS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()
ramus_add_benchmark(bench_derive bench_derive.cpp)
