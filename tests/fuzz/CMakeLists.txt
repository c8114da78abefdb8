# libFuzzer targets (RAMUS_FUZZ=ON with clang++). scripts/fuzz builds and runs them.
foreach(target fuzz_parse fuzz_derive fuzz_mesh fuzz_view)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ramus_core ramus_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
