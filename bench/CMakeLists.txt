# bench/ -- native yardstick for strata's speed benchmark.
#
# Included from the top-level CMakeLists.txt with add_subdirectory(bench);
# the binary lands in ${CMAKE_BINARY_DIR}/bench/reference_gauss.
#
# The reference is meant to be the fastest honest native loop, so it is built
# for the host CPU (-march=native) with -O3 -ffast-math (which also lets
# glibc's <math.h> route expf to libmvec's vector expf).  These flags are
# attached to this one target only: -march=native must not leak into the
# strata library/CLI, whose binaries may run on other machines, and
# -ffast-math must not change their numerics.

find_package(OpenMP REQUIRED COMPONENTS CXX)

add_executable(reference_gauss reference_gauss.cpp)

target_compile_features(reference_gauss PRIVATE cxx_std_17)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(reference_gauss PRIVATE -O3 -march=native -ffast-math)
else()
  message(WARNING "bench/reference_gauss: unknown compiler ${CMAKE_CXX_COMPILER_ID}; "
                  "building without -O3 -march=native -ffast-math")
endif()

# GCC + glibc vectorise expf through libmvec by themselves (under -ffast-math
# inside "omp simd").  Clang needs -fveclib=libmvec for that; without it the
# loop calls scalar expf.  Even with it, Clang 14 measured ~2x slower than
# GCC 12 on this loop, which would flatter strata: GCC is the intended
# compiler for this target (the speeds quoted in reference_gauss.cpp are
# GCC 12 ones).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-fveclib=libmvec STRATA_BENCH_HAVE_VECLIB_LIBMVEC)
  if(STRATA_BENCH_HAVE_VECLIB_LIBMVEC)
    target_compile_options(reference_gauss PRIVATE -fveclib=libmvec)
  else()
    message(WARNING "bench/reference_gauss: ${CMAKE_CXX_COMPILER_ID} "
                    "${CMAKE_CXX_COMPILER_VERSION} has no -fveclib=libmvec; expf will "
                    "not be vectorised, so the reference will be slower than with GCC")
  endif()
endif()

target_link_libraries(reference_gauss PRIVATE OpenMP::OpenMP_CXX)

# Keep the output in build/bench/ even if the parent project sets
# CMAKE_RUNTIME_OUTPUT_DIRECTORY (e.g. to put strata at build/strata);
# bench/speed.sh looks for BUILD/bench/reference_gauss.  (The $<1:...>
# generator expression stops multi-config generators adding a Release/ dir.)
set_target_properties(reference_gauss PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_CURRENT_BINARY_DIR}>")

# genz_gsl: GSL's plain, miser and vegas on the Genz battery (bench/genz/).
# Built only where GSL is installed (Debian: libgsl-dev), with the project's
# ordinary flags: it is a reference to compare against, not a speed record.
find_package(GSL QUIET)
if(GSL_FOUND)
  add_executable(genz_gsl genz_gsl.cpp)
  target_link_libraries(genz_gsl PRIVATE GSL::gsl GSL::gslcblas)
  set_target_properties(genz_gsl PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_CURRENT_BINARY_DIR}>")
endif()

# bvh_rays: rays per second of the render kernel's BVH traversal
# (kernels/render/bvh.cl) on the OpenCL device, against the tests'
# tessellated sphere. Built with the project's ordinary flags: the figure is
# the library's own, not a native reference.
add_executable(bvh_rays bvh_rays.cpp ${CMAKE_SOURCE_DIR}/tests/support/sphere_mesh.cpp)
target_link_libraries(bvh_rays PRIVATE strata_core)
target_include_directories(bvh_rays PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
set_target_properties(bvh_rays PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_CURRENT_BINARY_DIR}>")
