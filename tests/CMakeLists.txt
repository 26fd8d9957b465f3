# Tests: cmocka unit and property tests, and command-level tests, run by ctest.
find_library(CMOCKA_LIB cmocka)
find_path(CMOCKA_INCLUDE cmocka.h)
if(NOT CMOCKA_LIB OR NOT CMOCKA_INCLUDE)
  message(FATAL_ERROR "cmocka not found: install Debian's libcmocka-dev (make deps does it as root)")
endif()

function(fs_add_test src)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE})
  target_link_libraries(${name} PRIVATE fragsed_core ${CMOCKA_LIB})
  target_compile_definitions(${name} PRIVATE
    FS_BIN="$<TARGET_FILE:fragsed>" FS_SRC_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()

foreach(t test_rng test_rotation test_fragment test_settle test_run test_cli test_offlattice test_dust)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c)
    fs_add_test(${CMAKE_CURRENT_SOURCE_DIR}/${t}.c)
  endif()
endforeach()
foreach(src ${FS_PART_TESTS})
  fs_add_test(${src})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh)
  add_test(NAME kill_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:fragsed>)
endif()
# The refactoring guard: fixed-seed outputs of every model, deposit shape and a
# small analysis must keep their recorded hashes (tests/golden.sh).
add_test(NAME golden COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden.sh $<TARGET_FILE:fragsed>)
