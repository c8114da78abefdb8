# Every fuzz target replayed over its saved findings (tests/data/fuzz/<target>/) and the real
# grammars, built without libFuzzer so they run in the ordinary and the sanitizer suites.
foreach(target parse derive mesh)
  add_executable(replay_fuzz_${target} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${target}.cpp
                                       ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
  target_link_libraries(replay_fuzz_${target} PRIVATE ramus_core ramus_warnings)
  add_test(NAME fuzz_regressions_${target}
           COMMAND replay_fuzz_${target} ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${target}
                   ${PROJECT_SOURCE_DIR}/tests/data/grammars)
endforeach()
