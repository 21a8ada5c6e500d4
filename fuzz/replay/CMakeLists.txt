# Regression replay (added from tests/): each fuzz target linked with a plain main()
# (replay_main.cpp) instead of libFuzzer, in whatever build this is (Release, asan), run by ctest
# on every input that ever failed (fuzz/regressions/<name>/) and on the seed corpus
# (fuzz/corpus/<name>/, a smoke test of the target itself).
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)

foreach(name IN LISTS LIGHTCAST_FUZZ_TARGETS)
  add_executable(lightcast_replay_${name} ${LIGHTCAST_FUZZ_DIR}/${name}_fuzz.cpp replay_main.cpp)
  set_target_properties(lightcast_replay_${name} PROPERTIES OUTPUT_NAME ${name}_replay)
  target_include_directories(lightcast_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(lightcast_replay_${name} PRIVATE ${LIGHTCAST_FUZZ_LIBRARY_${name}}
                        lightcast_core)
  add_test(NAME fuzz_regressions.${name}
           COMMAND lightcast_replay_${name} ${LIGHTCAST_FUZZ_DIR}/regressions/${name}
                   ${LIGHTCAST_FUZZ_DIR}/corpus/${name})
  set_tests_properties(fuzz_regressions.${name} PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
