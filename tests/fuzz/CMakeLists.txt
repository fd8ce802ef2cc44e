# The config fuzz target's entry point (config_fuzz.cpp), twice: as a replay
# of files that every build has, and, with STRATA_FUZZ, as the libFuzzer
# target itself.

# Every crash the fuzzer has found is kept in regressions/ and replayed in
# every build, with the shipped configs and the seeds in seeds/ (configs
# that name the fixtures), whose jobs also check that their resolved form
# reads back (label unit: host code, no device).
set(STRATA_FUZZ_FIXTURES STRATA_FUZZ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
add_executable(strata_config_replay config_fuzz.cpp replay_main.cpp)
target_link_libraries(strata_config_replay PRIVATE strata_core)
target_compile_definitions(strata_config_replay PRIVATE ${STRATA_FUZZ_FIXTURES})
add_test(NAME config_fuzz_regressions
  COMMAND strata_config_replay ${CMAKE_SOURCE_DIR}/configs ${CMAKE_SOURCE_DIR}/tests/golden/battery.toml
          ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(config_fuzz_regressions PROPERTIES LABELS unit TIMEOUT 300)

if(STRATA_FUZZ)
  add_executable(strata_config_fuzz config_fuzz.cpp)
  target_compile_options(strata_config_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(strata_config_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(strata_config_fuzz PRIVATE strata_core)
  target_compile_definitions(strata_config_fuzz PRIVATE ${STRATA_FUZZ_FIXTURES})
endif()
