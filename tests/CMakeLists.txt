find_package(GTest REQUIRED)
include(GoogleTest)

# The tests by what they need: unit/ pure host code, device/ the OpenCL
# device through the library, cli/ the built strata executable as a child
# process. Shared helpers are in support/.
set(STRATA_UNIT_TESTS
  unit/batch_test.cpp
  unit/checkpoint_test.cpp
  unit/config_test.cpp
  unit/domain_test.cpp
  unit/moments_test.cpp
  unit/philox_test.cpp
  unit/plot_test.cpp
  unit/reducer_test.cpp
  unit/rejection_test.cpp
  unit/resolved_test.cpp
  unit/shard_test.cpp
  unit/sobol_test.cpp
  unit/stratify_test.cpp
  unit/sweep_test.cpp
  unit/tabulated_test.cpp
  unit/vegas_test.cpp)
set(STRATA_DEVICE_TESTS
  device/checkpoint_test.cpp
  device/domain_test.cpp
  device/integrate_test.cpp
  device/latin_test.cpp
  device/matrix_test.cpp
  device/philox_test.cpp
  device/program_cache_test.cpp
  device/rejection_test.cpp
  device/sobol_test.cpp
  device/tabulated_test.cpp
  device/target_test.cpp
  device/vegas_test.cpp)
set(STRATA_CLI_TESTS
  cli/batch_test.cpp
  cli/checkpoint_test.cpp
  cli/cli_test.cpp
  cli/golden_test.cpp
  cli/rejection_test.cpp
  cli/shard_test.cpp
  cli/sweep_test.cpp
  cli/tabulated_test.cpp
  cli/target_test.cpp
  cli/vegas_test.cpp)

add_executable(strata_tests
  support/config_support.cpp
  support/test_support.cpp
  support/cli_support.cpp
  ${STRATA_UNIT_TESTS}
  ${STRATA_DEVICE_TESTS}
  ${STRATA_CLI_TESTS})
target_link_libraries(strata_tests PRIVATE strata_core GTest::gtest_main)
target_include_directories(strata_tests PRIVATE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(strata_tests PRIVATE
  STRATA_BINARY="$<TARGET_FILE:strata>"
  STRATA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(strata_tests strata)

# The tests share one program cache inside the build tree: kernels compile
# once per build directory, and the user's own cache is left alone.
set(STRATA_TEST_ENV "STRATA_CACHE_DIR=${CMAKE_BINARY_DIR}/test-kernel-cache")
gtest_discover_tests(strata_tests
  DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "${STRATA_TEST_ENV}" TIMEOUT 600)
