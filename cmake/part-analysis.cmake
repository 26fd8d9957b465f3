# part-analysis.cmake: analysis and figures (issue 5): `fragsed analyze`,
# `fragsed render`, `fragsed hopper`, their library files and tests.
# Included by the top-level CMakeLists.txt before the fragsed executable is
# made.  Needs GSL (fits) and libpng (renderer); without them the three
# commands are left out and the rest of fragsed builds as before.
find_package(GSL)
find_package(PNG)
if(GSL_FOUND AND PNG_FOUND)
  list(APPEND FS_CORE_SOURCES_EXTRA
    ${CMAKE_SOURCE_DIR}/src/analysis.c
    ${CMAKE_SOURCE_DIR}/src/fit.c
    ${CMAKE_SOURCE_DIR}/src/plot.c
    ${CMAKE_SOURCE_DIR}/src/hopper.c
    ${CMAKE_SOURCE_DIR}/src/render.c)
  list(APPEND FS_CLI_SOURCES_EXTRA
    ${CMAKE_SOURCE_DIR}/src/cli/analyze_cmd.c
    ${CMAKE_SOURCE_DIR}/src/cli/render_cmd.c
    ${CMAKE_SOURCE_DIR}/src/cli/hopper_cmd.c)
  list(APPEND FS_CLI_DEFINITIONS FS_HAVE_ANALYZE=1 FS_HAVE_RENDER=1 FS_HAVE_HOPPER=1)
  list(APPEND FS_CORE_LIBS_EXTRA GSL::gsl PNG::PNG)
  list(APPEND FS_PART_TESTS
    ${CMAKE_SOURCE_DIR}/tests/test_analysis.c
    ${CMAKE_SOURCE_DIR}/tests/test_render.c
    ${CMAKE_SOURCE_DIR}/tests/test_hopper.c)
  find_program(FS_GNUPLOT gnuplot)
  if(NOT FS_GNUPLOT)
    message(STATUS "gnuplot not found: fragsed analyze will write figure scripts and data only")
  endif()
else()
  message(WARNING "GSL or libpng not found (Debian: libgsl-dev libpng-dev): "
                  "fragsed analyze, render and hopper are not built")
endif()
