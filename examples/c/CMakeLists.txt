# The example against an installed fragsed, found as a CMake package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build
#   build/example run1
# example links libfragsed.so (fragsed::fragsed), example_static libfragsed.a.
cmake_minimum_required(VERSION 3.20)
project(fragsed_example LANGUAGES C)
find_package(fragsed 0.1 REQUIRED)
add_executable(example example.c)
target_link_libraries(example PRIVATE fragsed::fragsed m)
if(TARGET fragsed::fragsed_static)
  add_executable(example_static example.c)
  target_link_libraries(example_static PRIVATE fragsed::fragsed_static m)
endif()
