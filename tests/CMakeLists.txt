find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(strata_tests
  test_support.cpp
  cli_support.cpp
  batch_test.cpp
  checkpoint_test.cpp
  shard_test.cpp
  sobol_test.cpp
  latin_test.cpp
  domain_test.cpp
  target_test.cpp
  sweep_test.cpp
  cli_test.cpp
  config_test.cpp
  integrate_test.cpp
  moments_test.cpp
  philox_test.cpp
  plot_test.cpp
  program_cache_test.cpp
  stratify_test.cpp
  vegas_test.cpp
  rejection_test.cpp
  tabulated_test.cpp
  warps_test.cpp
  matrix_test.cpp
  golden_test.cpp)
target_link_libraries(strata_tests PRIVATE strata_core GTest::gtest_main)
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
