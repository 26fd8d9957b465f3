# part-sweep.cmake: sweeps (issue 6): `fragsed sweep` (src/sweep.c in the
# library, src/cli/sweep_cmd.c in the command), the optional MPI driver
# `fragsed-mpi` (src/cli/sweep_mpi.c, built only when CMake finds MPI), and
# their tests.  Included by the top-level CMakeLists.txt before the fragsed
# executable is made.
list(APPEND FS_CORE_SOURCES_EXTRA ${CMAKE_SOURCE_DIR}/src/sweep.c)
list(APPEND FS_CLI_SOURCES_EXTRA ${CMAKE_SOURCE_DIR}/src/cli/sweep_cmd.c)
list(APPEND FS_CLI_DEFINITIONS FS_HAVE_SWEEP=1)
list(APPEND FS_PART_TESTS ${CMAKE_SOURCE_DIR}/tests/test_sweep.c)

if(FS_TESTS)
  # The kill-and-resume test of a whole sweep (tests/sweep_kill.sh).  The
  # executable is made after this file is read; generator expressions resolve
  # at generate time, so naming it here is fine.
  add_test(NAME sweep_kill
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/sweep_kill.sh $<TARGET_FILE:fragsed>)
endif()

find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  # fragsed-mpi runs every job as a child process `fragsed run` (the binary
  # next to it), like the local sweep: it only needs the library for the
  # sweep file, the directory and the job states.
  add_executable(fragsed-mpi ${CMAKE_SOURCE_DIR}/src/cli/sweep_mpi.c)
  add_dependencies(fragsed-mpi fs_version)
  target_link_libraries(fragsed-mpi PRIVATE fragsed_core MPI::MPI_C)
  message(STATUS "MPI found: building fragsed-mpi")
  find_program(FS_MPIRUN NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  if(FS_TESTS AND FS_MPIRUN)
    add_test(NAME sweep_mpi
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/sweep_mpi.sh ${FS_MPIRUN}
                     $<TARGET_FILE:fragsed-mpi> $<TARGET_FILE:fragsed>)
  endif()
else()
  message(STATUS "MPI not found (Debian: libopenmpi-dev openmpi-bin): fragsed-mpi is not built")
endif()
