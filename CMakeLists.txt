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

find_package(OpenCL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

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
  src/atomic_file.cpp
  src/checkpoint.cpp
  src/config.cpp
  src/counts.cpp
  src/device.cpp
  src/error.cpp
  src/exact_json.cpp
  src/hash.cpp
  src/integrator.cpp
  src/interrupt.cpp
  src/job.cpp
  src/kernel_source.cpp
  src/merge.cpp
  src/moments.cpp
  src/plot.cpp
  src/program_cache.cpp
  src/reducer.cpp
  src/progress.cpp
  src/result.cpp
  src/runner.cpp
  src/shard.cpp
  src/sobol.cpp
  src/stratify.cpp
  src/summary.cpp
  src/sweep.cpp
  src/vegas.cpp
  src/vegas_integrator.cpp
  ${STRATA_EMBEDDED})
# The source root too: the host includes kernels/common/shared.h, the numbers
# it shares with the kernels.
target_include_directories(strata_core PUBLIC
  ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(strata_core PUBLIC
  CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
  CL_HPP_ENABLE_EXCEPTIONS CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(strata_core PUBLIC OpenCL::OpenCL nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus Threads::Threads)
target_compile_options(strata_core PRIVATE -Wall -Wextra)

add_executable(strata src/main.cpp)
target_link_libraries(strata PRIVATE strata_core CLI11::CLI11)
set_target_properties(strata PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
