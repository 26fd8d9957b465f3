# Tests, run by ctest: unit and property tests (tests/unit/, cmocka, one file
# per module) and command-level tests (tests/cmd/: the command's contract,
# kill-and-resume, sweeps, the golden-output guard).
find_library(CMOCKA_LIB cmocka)
find_path(CMOCKA_INCLUDE cmocka.h)
if(NOT CMOCKA_LIB OR NOT CMOCKA_INCLUDE)
  message(FATAL_ERROR "cmocka not found: install Debian's libcmocka-dev (make deps does it as root)")
endif()

# A cmocka test program: tests/unit/NAME.c or tests/cmd/NAME.c.
function(fs_add_test src)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE fragsed_core ${CMOCKA_LIB})
  target_compile_definitions(${name} PRIVATE
    FS_BIN="$<TARGET_FILE:fragsed>" FS_SRC_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()

# A shell test: tests/cmd/NAME.sh, given the command (and more arguments).
function(fs_add_script name)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmd/${name}.sh ${ARGN})
endfunction()

set(FS_UNIT_TESTS
  test_assert
  test_fmath
  test_rng
  test_rotation
  test_fragment
  test_settle
  test_run
  test_offlattice
  test_dust
  test_sdd
  test_sdd3
  test_sdd2
  test_sdd_parallel
  test_cluster
  test_deposit
  test_sweep
  test_model
  test_parse
  test_options
  test_xyz
  test_inputs
  test_checkpoint
)
if(FS_HAVE_ANALYSIS)
  list(APPEND FS_UNIT_TESTS test_analysis test_local test_render test_hopper)
endif()
foreach(t ${FS_UNIT_TESTS})
  fs_add_test(${CMAKE_CURRENT_SOURCE_DIR}/unit/${t}.c)
endforeach()

fs_add_test(${CMAKE_CURRENT_SOURCE_DIR}/cmd/test_cli.c)
fs_add_script(kill_resume $<TARGET_FILE:fragsed>)
fs_add_script(sweep_kill $<TARGET_FILE:fragsed>)
# The parallel deposition: the sequential bytes on 1, 2 and 4 threads and with
# forced conflicts (tests/cmd/parallel.sh).
fs_add_script(parallel $<TARGET_FILE:fragsed>)
if(FS_HAVE_MPI AND FS_MPIRUN)
  fs_add_script(sweep_mpi ${FS_MPIRUN} $<TARGET_FILE:fragsed-mpi> $<TARGET_FILE:fragsed>)
endif()
# The refactoring guard: fixed-seed outputs of every model, deposit shape and a
# small analysis keep their recorded hashes (tests/cmd/golden.sh).
# The same guard with glibc's FMA and AVX2 variants switched off: the same
# bytes on every x86-64 machine (tests/cmd/hwcaps.sh).
if(FS_HAVE_ANALYSIS)
  fs_add_script(golden $<TARGET_FILE:fragsed>)
  fs_add_script(hwcaps $<TARGET_FILE:fragsed>)
endif()
# Habits, mechanised: the fs_ prefix on every exported symbol, and no function
# over 100 lines in src/.
fs_add_script(symbols $<TARGET_FILE:fragsed_core>)
# Hostile files: refused at once with exit 2, never read forever (issue 12).
fs_add_script(hostile $<TARGET_FILE:fragsed>)
# No function over 100 lines in src/ (issue 9: long functions hid the twins).
find_program(FS_PYTHON3 python3)
if(FS_PYTHON3)
  fs_add_script(funclen ${PROJECT_SOURCE_DIR})
endif()

# Under ThreadSanitizer every test runs with Archer loaded as the OpenMP tool
# (when found) and stops at the first report.
if(FS_SANITIZE STREQUAL "thread")
  get_property(fs_all_tests DIRECTORY PROPERTY TESTS)
  set(fs_tsan_env
      "TSAN_OPTIONS=halt_on_error=1 ignore_noninstrumented_modules=1 suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")
  if(FS_ARCHER)
    list(APPEND fs_tsan_env "OMP_TOOL_LIBRARIES=${FS_ARCHER}")
  endif()
  set_tests_properties(${fs_all_tests} PROPERTIES ENVIRONMENT "${fs_tsan_env}")
endif()
