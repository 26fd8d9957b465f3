# Analysis and figures: `fragsed analyze`, `render`, `hopper`.  Needs GSL (fits)
# and libpng (renderer); without them the three commands are left out and the
# rest of fragsed builds as before.
find_package(GSL)
find_package(PNG)
if(GSL_FOUND AND PNG_FOUND)
  set(FS_HAVE_ANALYSIS ON PARENT_SCOPE)
  target_sources(fragsed_core PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/analysis.c
    ${CMAKE_CURRENT_SOURCE_DIR}/analyze.c
    ${CMAKE_CURRENT_SOURCE_DIR}/group.c
    ${CMAKE_CURRENT_SOURCE_DIR}/series.c
    ${CMAKE_CURRENT_SOURCE_DIR}/local.c
    ${CMAKE_CURRENT_SOURCE_DIR}/figures.c
    ${CMAKE_CURRENT_SOURCE_DIR}/report_md.c
    ${CMAKE_CURRENT_SOURCE_DIR}/report.c
    ${CMAKE_CURRENT_SOURCE_DIR}/fit.c
    ${CMAKE_CURRENT_SOURCE_DIR}/plot.c
    ${CMAKE_CURRENT_SOURCE_DIR}/hopper.c
    ${CMAKE_CURRENT_SOURCE_DIR}/compare.c
    ${CMAKE_CURRENT_SOURCE_DIR}/render.c
    ${CMAKE_CURRENT_SOURCE_DIR}/text.c)
  target_link_libraries(fragsed_core PUBLIC GSL::gsl PNG::PNG)
  find_program(FS_GNUPLOT gnuplot)
  if(NOT FS_GNUPLOT)
    message(STATUS "gnuplot not found: fragsed analyze will write figure scripts and data only")
  endif()
else()
  set(FS_HAVE_ANALYSIS OFF PARENT_SCOPE)
  message(WARNING "GSL or libpng not found (Debian: libgsl-dev libpng-dev): "
                  "fragsed analyze, render and hopper are not built")
endif()
