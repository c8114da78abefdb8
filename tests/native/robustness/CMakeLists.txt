# Every fuzz target replayed over its saved findings (tests/data/fuzz/<target>/) and the real
# grammars (the view target's seeds are its folder alone), built without libFuzzer so they run in
# the ordinary and the sanitizer suites.
foreach(target parse derive mesh view)
  add_executable(replay_fuzz_${target} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${target}.cpp
                                       ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
  target_link_libraries(replay_fuzz_${target} PRIVATE ramus_core ramus_warnings)
  set(inputs ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${target})
  if(NOT target STREQUAL "view")
    list(APPEND inputs ${PROJECT_SOURCE_DIR}/tests/data/grammars)
  endif()
  add_test(NAME fuzz_regressions_${target} COMMAND replay_fuzz_${target} ${inputs})
endforeach()
