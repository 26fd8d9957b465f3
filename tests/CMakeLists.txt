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
  # (a bound on a hang, far above any test's time in the slowest lane)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout"
                                          TIMEOUT 900)
endfunction()

# A shell test: tests/cmd/NAME.sh, given the command (and more arguments).
function(fs_add_script name)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmd/${name}.sh ${ARGN})
endfunction()

set(FS_UNIT_TESTS
  test_assert
  test_fmath
  test_dtoa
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
  test_api
)
if(FS_HAVE_ANALYSIS)
  list(APPEND FS_UNIT_TESTS test_analysis test_local test_figures test_render test_hopper test_compare)
endif()
foreach(t ${FS_UNIT_TESTS})
  fs_add_test(${CMAKE_CURRENT_SOURCE_DIR}/unit/${t}.c)
endforeach()

fs_add_test(${CMAKE_CURRENT_SOURCE_DIR}/cmd/test_cli.c)
if(FS_HAVE_ANALYSIS)
  # analyze, render and hopper exist: test_cli tests them too
  target_compile_definitions(test_cli PRIVATE FS_HAVE_ANALYSIS=1)
endif()
fs_add_script(kill_resume $<TARGET_FILE:fragsed>)
fs_add_script(snapshots $<TARGET_FILE:fragsed>)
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
  # fragsed compare's exit statuses, and the chapter driver on one tiny example.
  fs_add_script(chapter $<TARGET_FILE:fragsed>)
endif()
# Habits, mechanised: the fs_ prefix on every exported symbol, and no function
# over 100 lines in src/.
fs_add_script(symbols $<TARGET_FILE:fragsed_core>)
# libfragsed.so exports exactly the FS_API functions of the public header.
add_test(NAME symbols_shared COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmd/symbols.sh
         $<TARGET_FILE:fragsed_shared> ${PROJECT_SOURCE_DIR}/include/fragsed.h)
# The install tree: install into a temporary prefix, build examples/c against
# it with pkg-config and with find_package, run it, compare with the command
# (tests/cmd/install.sh).  Not in the sanitizer builds: a program built
# without the sanitizers cannot load an instrumented libfragsed.so.
find_program(FS_PKG_CONFIG pkg-config)
if(NOT FS_SANITIZE AND NOT FS_FUZZ)
  if(FS_PKG_CONFIG)
    add_test(NAME install_example
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmd/install.sh ${PROJECT_BINARY_DIR}
                     ${PROJECT_SOURCE_DIR})
  else()
    message(STATUS "pkg-config not found (Debian: pkgconf): the install test is skipped")
  endif()
endif()
# The Python module (python/): its pytest suite on the build's libfragsed.so
# and the command, and `pip install ./python` offline into a venv.  The
# interpreter is the first of PATH's python3 and /usr/bin/python3 (Debian's,
# which sees python3-numpy) that has numpy and pytest.  Not in the sanitizer
# builds either: python3 is not instrumented, so it cannot load them.
if(NOT FS_SANITIZE AND NOT FS_FUZZ)
  set(FS_TEST_PYTHON "" CACHE FILEPATH
      "python3 with numpy and pytest for the Python module's tests (empty: search)")
  set(fs_py "${FS_TEST_PYTHON}")
  if(NOT fs_py)
    find_program(fs_path_python3 python3)
    foreach(cand ${fs_path_python3} /usr/bin/python3)
      if(NOT fs_py AND EXISTS ${cand})
        execute_process(COMMAND ${cand} -c "import numpy, pytest" RESULT_VARIABLE rc
                        OUTPUT_QUIET ERROR_QUIET)
        if(rc EQUAL 0)
          set(fs_py ${cand})
        endif()
      endif()
    endforeach()
  endif()
  if(fs_py)
    add_test(NAME python_module
             COMMAND ${fs_py} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(python_module PROPERTIES ENVIRONMENT
      "FRAGSED_LIBRARY=$<TARGET_FILE:fragsed_shared>;FRAGSED_BIN=$<TARGET_FILE:fragsed>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
    # examples/python in its quick form: h_inf/h0 grows with ell, sublinearly
    add_test(NAME python_example
             COMMAND ${fs_py} ${PROJECT_SOURCE_DIR}/examples/python/h_inf_ell.py --quick
                     --out ${CMAKE_CURRENT_BINARY_DIR}/h_inf_ell.png)
    set_tests_properties(python_example PROPERTIES
      PASS_REGULAR_EXPRESSION "fit on ell >= 4: h_inf/h0 = [0-9.]+ ell\\^0\\.[0-9]+"
      ENVIRONMENT "FRAGSED_LIBRARY=$<TARGET_FILE:fragsed_shared>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
    execute_process(COMMAND ${fs_py} -c "import venv, ensurepip" RESULT_VARIABLE rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      add_test(NAME python_install
               COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmd/python_install.sh ${fs_py}
                       ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
      set_tests_properties(python_install PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
    else()
      message(STATUS "${fs_py} has no venv/ensurepip (Debian: python3-venv): python_install is skipped")
    endif()
  else()
    set(fs_why "no python3 with numpy and pytest (Debian: python3-numpy python3-pytest)")
    message(STATUS "${fs_why}: the Python module's tests are skipped")
    add_test(NAME python_module COMMAND ${CMAKE_COMMAND} -E echo "python_module: skipped: ${fs_why}")
    set_tests_properties(python_module PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
  endif()
endif()
# Hostile files: refused at once with exit 2, never read forever (issue 12).
fs_add_script(hostile $<TARGET_FILE:fragsed>)
# The README's commands fit together (a render reads only snapshots its runs write).
fs_add_script(readme ${PROJECT_SOURCE_DIR} $<TARGET_FILE:fragsed>)
# The bench's counting patch still applies to the engine (tests/cmd/bench_patch.sh).
fs_add_script(bench_patch ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_patch PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
# docs/api.md names every function fragsed.h exports.
fs_add_script(api_doc ${PROJECT_SOURCE_DIR})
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
