# examples/: small programs that use strata as a library (include/strata/
# only), built against strata_core.
add_executable(strata_example_integrate integrate_string.cpp)
target_link_libraries(strata_example_integrate PRIVATE strata_core)
set_target_properties(strata_example_integrate PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_CURRENT_BINARY_DIR}>")
if(STRATA_BUILD_TESTS)
  # Passes when the example's estimate lies within 4 standard errors of the
  # exact value (it prints how many it is off).
  add_test(NAME Example.IntegratesATomlString COMMAND strata_example_integrate)
  set_tests_properties(Example.IntegratesATomlString PROPERTIES LABELS device
    ENVIRONMENT "STRATA_CACHE_DIR=${CMAKE_BINARY_DIR}/test-kernel-cache"
    PASS_REGULAR_EXPRESSION "gauss-2d on .*: 0\\.557[0-9]* ± .* \\([0-3]\\.[0-9][0-9] standard errors")
endif()
