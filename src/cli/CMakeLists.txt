# The commands: `fragsed` (every subcommand) and, when CMake finds MPI, the
# cluster sweep driver `fragsed-mpi`.
set(FS_CLI_SOURCES main.c run_cmd.c progress.c deposit_cmd.c sweep_cmd.c manual.c)
if(FS_HAVE_ANALYSIS)
  list(APPEND FS_CLI_SOURCES analyze_cmd.c render_cmd.c hopper_cmd.c compare_cmd.c)
endif()
add_executable(fragsed ${FS_CLI_SOURCES})
add_dependencies(fragsed fs_version)
target_link_libraries(fragsed PRIVATE fragsed_core)
if(FS_HAVE_ANALYSIS)
  # analyze, render and hopper: main.c lists them only when they are built
  target_compile_definitions(fragsed PRIVATE FS_HAVE_ANALYSIS=1)
endif()
# Place the command at the top of the build tree, where the docs and scripts
# expect it (build/fragsed).
set_target_properties(fragsed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  # fragsed-mpi runs every job as a child process `fragsed run` (the binary
  # next to it), like the local sweep: it only needs the library for the
  # sweep file, the directory and the job states.
  add_executable(fragsed-mpi sweep_mpi.c)
  add_dependencies(fragsed-mpi fs_version)
  target_link_libraries(fragsed-mpi PRIVATE fragsed_core MPI::MPI_C)
  set_target_properties(fragsed-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  set(FS_HAVE_MPI ON PARENT_SCOPE)
  find_program(FS_MPIRUN NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  set(FS_MPIRUN ${FS_MPIRUN} PARENT_SCOPE)
  message(STATUS "MPI found: building fragsed-mpi")
else()
  set(FS_HAVE_MPI OFF PARENT_SCOPE)
  message(STATUS "MPI not found (Debian: libopenmpi-dev openmpi-bin): fragsed-mpi is not built")
endif()

# The manual page and the bash completion, written by the command from its
# option tables (fragsed help --man, fragsed completion bash), so they name
# every option --help names; installed with the command.
set(FS_MAN ${PROJECT_BINARY_DIR}/fragsed.1)
set(FS_COMPLETION ${PROJECT_BINARY_DIR}/fragsed.bash-completion)
add_custom_command(OUTPUT ${FS_MAN} ${FS_COMPLETION}
  COMMAND sh -c "'$<TARGET_FILE:fragsed>' help --man > '${FS_MAN}'"
  COMMAND sh -c "'$<TARGET_FILE:fragsed>' completion bash > '${FS_COMPLETION}'"
  DEPENDS fragsed VERBATIM
  COMMENT "fragsed.1 and the bash completion from the option tables")
add_custom_target(fragsed_manual ALL DEPENDS ${FS_MAN} ${FS_COMPLETION})
include(GNUInstallDirs)
install(FILES ${FS_MAN} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${FS_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
  RENAME fragsed)
