# part-sdd.cmake: the 3D steepest-descent deposition engine (src/sdd3.c, sdd.md),
# its clusters (src/cluster.c), the `fragsed deposit` command and its tests.
# Included by the top-level CMakeLists.txt before fragsed_core's extra sources
# and the fragsed executable are set up.
list(APPEND FS_CORE_SOURCES_EXTRA
  ${CMAKE_SOURCE_DIR}/src/sdd3.c
  ${CMAKE_SOURCE_DIR}/src/cluster.c)
list(APPEND FS_CLI_SOURCES_EXTRA ${CMAKE_SOURCE_DIR}/src/cli/deposit_cmd.c)
list(APPEND FS_CLI_DEFINITIONS FS_HAVE_DEPOSIT=1)
list(APPEND FS_PART_TESTS ${CMAKE_SOURCE_DIR}/tests/test_sdd3.c)
