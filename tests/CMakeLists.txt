find_package(GTest REQUIRED)
include(GoogleTest)

# The tests by what they need: unit/ pure host code, device/ the OpenCL
# device through the library, cli/ the built strata executable as a child
# process. Shared helpers are in support/.
set(STRATA_UNIT_TESTS
  unit/batch_loop_test.cpp
  unit/batch_test.cpp
  unit/bvh_test.cpp
  unit/checkpoint_test.cpp
  unit/config_test.cpp
  unit/deep_key_test.cpp
  unit/domain_test.cpp
  unit/grid_config_test.cpp
  unit/components_config_test.cpp
  unit/image_module_test.cpp
  unit/image_output_test.cpp
  unit/image_figures_test.cpp
  unit/integrity_test.cpp
  unit/limits_test.cpp
  unit/median_test.cpp
  unit/moments_test.cpp
  unit/obj_test.cpp
  unit/philox_test.cpp
  unit/plot_test.cpp
  unit/reducer_test.cpp
  unit/rejection_test.cpp
  unit/render_config_test.cpp
  unit/resolved_test.cpp
  unit/scene_data_test.cpp
  unit/shard_test.cpp
  unit/sobol_test.cpp
  unit/sphere_mesh_test.cpp
  unit/stratify_test.cpp
  unit/sweep_test.cpp
  unit/tabulated_test.cpp
  unit/vegas_test.cpp)
set(STRATA_DEVICE_TESTS
  device/bvh_test.cpp
  device/checkpoint_test.cpp
  device/domain_test.cpp
  device/grid_test.cpp
  device/components_test.cpp
  device/integrate_test.cpp
  device/latin_test.cpp
  device/matrix_test.cpp
  device/philox_test.cpp
  device/program_cache_test.cpp
  device/render_points_test.cpp
  device/render_test.cpp
  device/rejection_test.cpp
  device/sobol_test.cpp
  device/stratified_test.cpp
  device/tabulated_test.cpp
  device/target_test.cpp
  device/vegas_genz_test.cpp
  device/vegas_nets_test.cpp
  device/vegas_test.cpp
  device/warps_test.cpp)
set(STRATA_CLI_TESTS
  cli/batch_test.cpp
  cli/checkpoint_test.cpp
  cli/cli_test.cpp
  cli/compare_test.cpp
  cli/golden_test.cpp
  cli/grid_test.cpp
  cli/components_test.cpp
  cli/image_module_test.cpp
  cli/integrity_test.cpp
  cli/isolation_test.cpp
  cli/rejection_test.cpp
  cli/render_test.cpp
  cli/render_sweep_test.cpp
  cli/shard_test.cpp
  cli/sweep_test.cpp
  cli/tabulated_test.cpp
  cli/target_test.cpp
  cli/validate_test.cpp
  cli/vegas_test.cpp)

# Host helpers any test binary may use (configs from TOML text, config
# issues): no device, no child process.
add_library(strata_test_config STATIC support/config_support.cpp)
target_link_libraries(strata_test_config PUBLIC strata_core GTest::gtest)
target_include_directories(strata_test_config PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/support)

# Generated geometry (a tessellated sphere and its OBJ text) for the tests
# that render or trace meshes: host code, for any binary.
add_library(strata_test_mesh STATIC support/sphere_mesh.cpp)
target_link_libraries(strata_test_mesh PUBLIC strata_core)
target_include_directories(strata_test_mesh PUBLIC ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_CURRENT_SOURCE_DIR}/support)

# The tests share one program cache inside the build tree: kernels compile
# once per build directory, and the user's own cache is left alone.
set(STRATA_TEST_ENV "STRATA_CACHE_DIR=${CMAKE_BINARY_DIR}/test-kernel-cache")

# One binary per label: `ctest -L unit`, `ctest -L device`, `ctest -L cli`.
function(strata_test_binary name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE strata_test_config strata_test_mesh GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE STRATA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Images are written and read through the image module, loaded at run time.
  add_dependencies(${name} strata_image)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS ${label} ENVIRONMENT "${STRATA_TEST_ENV}" TIMEOUT 600)
endfunction()

# unit: pure host code; it links neither the device fixture nor the child
# process helpers, and passes with no OpenCL platform at all.
strata_test_binary(strata_unit_tests unit ${STRATA_UNIT_TESTS})

# device: the OpenCL device through the library, one device and one program
# cache for the whole binary (support/test_support.cpp).
strata_test_binary(strata_device_tests device support/test_support.cpp ${STRATA_DEVICE_TESTS})

# cli: build/strata run as a child process (support/cli_support.cpp), so the
# executable is built first.
strata_test_binary(strata_cli_tests cli support/cli_support.cpp ${STRATA_CLI_TESTS})
target_compile_definitions(strata_cli_tests PRIVATE STRATA_BINARY="$<TARGET_FILE:strata>")
add_dependencies(strata_cli_tests strata)

# The config fuzz target and the replay of its regressions (fuzz/).
add_subdirectory(fuzz)
