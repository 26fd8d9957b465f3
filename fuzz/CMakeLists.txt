# Fuzz targets, one per reader (fuzz/README.md).  In every build each target is
# linked with replay.c and replays its corpus (fuzz/corpus/TARGET) and every
# crash input found so far (fuzz/crashes/TARGET) as a ctest test.  With
# -DFS_FUZZ=ON and clang, each is also built as a libFuzzer binary
# (fuzz-TARGET) for `make fuzz`.
set(FS_FUZZ_TARGETS params sweep checkpoint xyz cluster decimal)
if(FS_HAVE_ANALYSIS)
  list(APPEND FS_FUZZ_TARGETS rundir)
endif()
foreach(t ${FS_FUZZ_TARGETS})
  add_executable(replay_${t} replay.c common.c fuzz_${t}.c)
  target_link_libraries(replay_${t} PRIVATE fragsed_core)
  if(FS_TESTS)
    add_test(NAME fuzz_replay_${t}
             COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 120)
  endif()
  if(FS_FUZZ)
    add_executable(fuzz-${t} common.c fuzz_${t}.c)
    target_compile_options(fuzz-${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz-${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz-${t} PRIVATE fragsed_core)
  endif()
endforeach()
