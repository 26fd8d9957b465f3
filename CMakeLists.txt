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

option(FS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FS_TESTS "Build the tests" ON)
if(FS_TESTS)
  enable_testing()
endif()

# Warnings are errors.  No -march=native and no FMA contraction: the same seed
# must give the same bytes on every x86-64 machine, and contraction changes the
# rounding of floating-point expressions.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes -Werror -ffp-contract=off)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG")
if(FS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(ZLIB REQUIRED)
find_package(OpenMP COMPONENTS C)

# Version and commit, for the provenance written into every run directory:
# regenerated at every build (cmake/version.cmake).
set(FS_VERSION_H ${CMAKE_BINARY_DIR}/generated/fs_version.h)
add_custom_target(fs_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/src/version.h.in -DDST=${FS_VERSION_H}
          -DROOT=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${FS_VERSION_H}
  COMMENT "" VERBATIM)

set(FS_CORE_SOURCES
  src/error.c
  src/params.c
  src/rotation.c
  src/lattice.c
  src/fragment.c
  src/settle_lattice.c
  src/observe.c
  src/checkpoint.c
  src/xyz.c
  src/model.c
  src/model_lattice.c
  src/model_offlattice.c
  src/fragment_offlattice.c
  src/dustfree.c
  src/util.c
  src/run.c
)
add_library(fragsed_core STATIC ${FS_CORE_SOURCES})
# (the parts below may add sources to it)
target_include_directories(fragsed_core PUBLIC include src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(fragsed_core PUBLIC ZLIB::ZLIB m)
add_dependencies(fragsed_core fs_version)
if(OpenMP_C_FOUND)
  target_link_libraries(fragsed_core PUBLIC OpenMP::OpenMP_C)
  target_compile_definitions(fragsed_core PUBLIC FS_HAVE_OPENMP=1)
endif()

set(FS_CLI_SOURCES src/cli/main.c src/cli/run_cmd.c src/cli/progress.c)

# Parts added by later capabilities (each owns one file cmake/part-NAME.cmake,
# which may append to FS_CORE_SOURCES_EXTRA and FS_CLI_SOURCES_EXTRA, and add tests).
set(FS_CORE_SOURCES_EXTRA "")
set(FS_CLI_SOURCES_EXTRA "")
set(FS_CLI_DEFINITIONS "")
set(FS_CORE_LIBS_EXTRA "")
set(FS_PART_TESTS "")
file(GLOB FS_PARTS ${CMAKE_SOURCE_DIR}/cmake/part-*.cmake)
list(SORT FS_PARTS)
foreach(part ${FS_PARTS})
  include(${part})
endforeach()
if(FS_CORE_SOURCES_EXTRA)
  target_sources(fragsed_core PRIVATE ${FS_CORE_SOURCES_EXTRA})
endif()
if(FS_CORE_LIBS_EXTRA)
  target_link_libraries(fragsed_core PUBLIC ${FS_CORE_LIBS_EXTRA})
endif()

add_executable(fragsed ${FS_CLI_SOURCES} ${FS_CLI_SOURCES_EXTRA})
add_dependencies(fragsed fs_version)
target_link_libraries(fragsed PRIVATE fragsed_core)
target_compile_definitions(fragsed PRIVATE ${FS_CLI_DEFINITIONS})

if(FS_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
