# part-sdd2.cmake: the 2D steepest-descent deposition engine (src/sdd2.c, sdd.md
# restricted to the x-z plane) and its tests.  It shares the root solver, the
# periodic wraps and the column search with the 3D engine (src/sdd_common.h).
list(APPEND FS_CORE_SOURCES_EXTRA ${CMAKE_SOURCE_DIR}/src/sdd2.c)
list(APPEND FS_PART_TESTS ${CMAKE_SOURCE_DIR}/tests/test_sdd2.c)
