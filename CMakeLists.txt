# fragsed: fragmentation-sedimentation cycles of cohesive powders.
# The library (fragsed_core), the command (fragsed), the tests (ctest) and the
# benchmarks.  Optional parts are found with find_package and skipped cleanly.
cmake_minimum_required(VERSION 3.20)
project(fragsed VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(FS_SANITIZE OFF CACHE STRING
    "Sanitizers: OFF, ON (AddressSanitizer + UBSan), or ubsan (clang: UBSan with float-cast-overflow)")
option(FS_TESTS "Build the tests" ON)
option(FS_FUZZ "Build the libFuzzer targets (clang; make fuzz)" OFF)
if(FS_TESTS)
  enable_testing()
endif()

# Warnings are errors.  No -march=native and no FMA contraction: the same seed
# must give the same bytes on every x86-64 machine, and contraction changes the
# rounding of floating-point expressions.  No auto-vectorisation either: with
# an instruction set that has FMA (CFLAGS=-march=native, x86-64-v3), GCC 12's
# vectorisers fuse the products of a rotation (x c - y s, x s + y c: they take
# it for a complex product) into vfmaddsub despite -ffp-contract=off, and
# every run with clusters then has other bytes.  Without vectorisation the
# golden test's 115 files are the same with -march=x86-64, x86-64-v3 and
# native; the default build's speed is unchanged within 1 % (bench/README.md,
# nineteenth session).
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes -Werror -ffp-contract=off -fno-tree-vectorize)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
# Release at -O3: the same bytes as -O2 (IEEE arithmetic either way; no fast
# math, no contraction), and the SDD engine runs 5-10 % faster
# (bench/README.md, thirteenth session).  The sanitizer builds stay at -O2 -g.
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG")
if(FS_FUZZ)
  # Coverage for libFuzzer in every object (the fuzz binaries link the runtime),
  # with ASan and UBSan so that a bad read is a finding, not a silent wrong value.
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FS_FUZZ=ON needs clang (CC=clang)")
  endif()
  add_compile_definitions(FS_ASSERTIONS=1)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
elseif(FS_SANITIZE STREQUAL "thread")
  # ThreadSanitizer (make test-tsan): the parallel deposition's workers.  With
  # clang's OpenMP runtime and its Archer tool (found below) TSan also sees the
  # runtime's own synchronisation; invariants on.
  add_compile_definitions(FS_ASSERTIONS=1)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
elseif(FS_SANITIZE STREQUAL "ubsan")
  # clang's UBSan with the checks gcc lacks: float-to-integer casts out of
  # range (NaN, inf, huge values from hostile input) and implicit integer
  # truncation of signed values; invariants on, as in the other sanitizer build.
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FS_SANITIZE=ubsan needs clang (CC=clang)")
  endif()
  add_compile_definitions(FS_ASSERTIONS=1)
  add_compile_options(-fsanitize=undefined,float-cast-overflow,float-divide-by-zero
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=undefined,float-cast-overflow,float-divide-by-zero)
elseif(FS_SANITIZE)
  # The sanitizer build also checks the invariants stated with FS_ASSERT.
  add_compile_definitions(FS_ASSERTIONS=1)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(ZLIB REQUIRED)
find_package(OpenMP COMPONENTS C)
if(FS_SANITIZE STREQUAL "thread" AND OpenMP_C_FOUND)
  # Archer, the OpenMP tool that tells TSan about the runtime's barriers
  # (Debian: part of libomp-dev), beside the OpenMP runtime library.
  foreach(lib ${OpenMP_C_LIBRARIES})
    get_filename_component(dir ${lib} DIRECTORY)
    list(APPEND FS_OMP_DIRS ${dir})
  endforeach()
  find_library(FS_ARCHER NAMES archer HINTS ${FS_OMP_DIRS})
endif()

# Version and commit, for the provenance written into every run directory:
# regenerated at every build (cmake/version.cmake).
set(FS_VERSION_H ${CMAKE_BINARY_DIR}/generated/fs_version.h)
add_custom_target(fs_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/src/version.h.in -DDST=${FS_VERSION_H}
          -DROOT=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${FS_VERSION_H}
  COMMENT "" VERBATIM)

# One CMakeLists per directory: the simulation core (src/), analysis and
# figures (src/analysis/, needs GSL and libpng), sweeps (src/sweep/), the
# commands (src/cli/), tests and benchmarks.
add_subdirectory(src)
add_subdirectory(src/analysis)
add_subdirectory(src/sweep)
add_subdirectory(src/cli)
# The installable libraries (libfragsed.so, libfragsed.a), fragsed.pc, the
# CMake package and the install rules.
include(cmake/install.cmake)

if(FS_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
add_subdirectory(fuzz)
