cmake_minimum_required(VERSION 3.20)
project(strata VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRATA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STRATA_BUILD_BENCH "Build the native reference benchmarks in bench/" ON)
option(STRATA_BUILD_EXAMPLES "Build the library examples in examples/" ON)
# Guards (scripts/sanitize.sh, scripts/fuzz.sh). STRATA_SANITIZE instruments
# strata's own host code (library, executable, tests, examples, benchmarks)
# with a -fsanitize= list such as address,undefined; the kernels run in the
# OpenCL driver and are not instrumented. Undefined behaviour stops the
# program rather than printing and going on, so a test that hits it fails.
set(STRATA_SANITIZE "" CACHE STRING "Sanitizers for the host code, e.g. address,undefined")
# STRATA_FUZZ adds the libFuzzer target of config reading (tests/fuzz/),
# with the library instrumented for its coverage; it needs clang.
option(STRATA_FUZZ "Build the libFuzzer target of config reading (clang only)" OFF)
if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=${STRATA_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${STRATA_SANITIZE})
  if(STRATA_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  # Bounds checks in the standard containers' operator[] and the like: what
  # ASan misses inside a vector's capacity. They leave the ABI unchanged.
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
endif()
if(STRATA_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRATA_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-15")
endif()

find_package(OpenCL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake package names OpenCV's
# include directory, which only its -dev package (not needed here) has. Only
# the image module (strata_image, below) links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# The OBJ reader of meshes (src/scene/obj.cpp).
find_package(tinyobjloader REQUIRED)

# Kernels are real .cl files, embedded into the library at build time so that
# build/strata runs from any working directory.
file(GLOB_RECURSE STRATA_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_SOURCE_DIR}/kernels/*.h)
file(GLOB STRATA_TABLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/data/*.txt)
set(STRATA_EMBEDDED ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${STRATA_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${STRATA_EMBEDDED} -DDIR=${CMAKE_SOURCE_DIR}/kernels
          -DDATA=${CMAKE_SOURCE_DIR}/data
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${STRATA_KERNELS} ${STRATA_TABLES} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels")

configure_file(${CMAKE_SOURCE_DIR}/cmake/version.hpp.in
               ${CMAKE_BINARY_DIR}/generated/strata/version.hpp @ONLY)

add_library(strata_core STATIC
  src/cl/device.cpp
  src/cl/error.cpp
  src/cl/kernel_source.cpp
  src/cl/program_cache.cpp
  src/config/c_names.cpp
  src/config/c_text.cpp
  src/config/config.cpp
  src/config/grid_keys.cpp
  src/config/component_keys.cpp
  src/config/importance_keys.cpp
  src/config/integrate_keys.cpp
  src/config/job.cpp
  src/config/material_keys.cpp
  src/config/render_keys.cpp
  src/config/render_names.cpp
  src/config/render_resolved.cpp
  src/config/resolve.cpp
  src/config/scene_keys.cpp
  src/config/scene_values.cpp
  src/config/shape_keys.cpp
  src/config/sweep_keys.cpp
  src/config/toml_util.cpp
  src/config/transform_keys.cpp
  src/config/vegas_keys.cpp
  src/core/atomic_file.cpp
  src/core/checkpoint.cpp
  src/core/counts.cpp
  src/core/exact_json.cpp
  src/core/files.cpp
  src/core/fit.cpp
  src/core/median.cpp
  src/core/hash.cpp
  src/core/interrupt.cpp
  src/core/job_lock.cpp
  src/core/moments.cpp
  src/core/comoments.cpp
  src/core/plot.cpp
  src/core/reducer.cpp
  src/core/shard.cpp
  src/core/tallies.cpp
  src/core/text.cpp
  src/integrate/grid_job.cpp
  src/integrate/integrate_job.cpp
  src/integrate/integrate_source.cpp
  src/integrate/integrator.cpp
  src/integrate/vegas.cpp
  src/integrate/vegas_integrator.cpp
  src/integrate/vegas_job.cpp
  src/render/image_figures.cpp
  src/render/image_reduction.cpp
  src/render/render_job.cpp
  src/render/scene_data.cpp
  src/rng/sobol.cpp
  src/rng/grid.cpp
  src/scene/bvh.cpp
  src/scene/obj.cpp
  src/scene/transform.cpp
  src/scene/triangle_bvh.cpp
  src/run/batch_loop.cpp
  src/run/engine.cpp
  src/run/grid_output.cpp
  src/run/image_module.cpp
  src/run/image_output.cpp
  src/run/integrity.cpp
  src/run/kinds.cpp
  src/run/merge.cpp
  src/run/parts.cpp
  src/run/render_sweep.cpp
  src/run/result_json.cpp
  src/run/run.cpp
  src/run/sweep.cpp
  src/run/values_sweep.cpp
  ${STRATA_EMBEDDED})
target_include_directories(strata_core PUBLIC
  ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
# The library's own internal headers ("core/kind.hpp"), kept off its public
# include path, and the source root, for kernels/common/shared.h: the numbers
# the host shares with the kernels.
target_include_directories(strata_core PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
target_compile_definitions(strata_core PUBLIC
  CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
  CL_HPP_ENABLE_EXCEPTIONS CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(strata_core PUBLIC OpenCL::OpenCL nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus tinyobjloader::tinyobjloader Threads::Threads
          ${CMAKE_DL_LIBS})
target_compile_options(strata_core PRIVATE -Wall -Wextra)
if(STRATA_FUZZ)
  target_compile_options(strata_core PRIVATE -fsanitize=fuzzer-no-link)
endif()

# The image module: the only code that calls OpenImageIO, a shared object of
# its own that strata_core loads with dlopen when a job first writes or
# reads an image (src/run/image_module.cpp), so that no other process pays
# for loading OpenImageIO's few hundred shared libraries. It is built beside
# build/strata; the loader also knows this directory, for the test binaries.
add_library(strata_image MODULE src/run/image_module_oiio.cpp)
target_include_directories(strata_image PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(strata_image PRIVATE PkgConfig::OIIO)
target_compile_options(strata_image PRIVATE -Wall -Wextra)
set_target_properties(strata_image PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  CXX_VISIBILITY_PRESET hidden)
set_source_files_properties(src/run/image_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "STRATA_IMAGE_MODULE_FILE=\"$<TARGET_FILE_NAME:strata_image>\";STRATA_IMAGE_MODULE_DIR=\"$<TARGET_FILE_DIR:strata_image>\"")

add_executable(strata
  src/cli/compare_command.cpp
  src/cli/compare_table.cpp
  src/cli/executor.cpp
  src/cli/main.cpp
  src/cli/merge_command.cpp
  src/cli/preamble.cpp
  src/cli/progress.cpp
  src/cli/request.cpp
  src/cli/run_command.cpp
  src/cli/supervisor.cpp
  src/cli/sweep_command.cpp
  src/cli/summary.cpp
)
target_link_libraries(strata PRIVATE strata_core CLI11::CLI11)
target_include_directories(strata PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
set_target_properties(strata PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(strata strata_image)

if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STRATA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(STRATA_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
