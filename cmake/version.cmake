# version.cmake: run at build time (not only at configure time), so that the
# commit written into every run's params is the one the binary was built from.
# Inputs: SRC (version.h.in), DST (generated header), ROOT (source tree), VERSION.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${ROOT}
                OUTPUT_VARIABLE FS_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT FS_GIT_COMMIT)
  set(FS_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no
                  WORKING_DIRECTORY ${ROOT} OUTPUT_VARIABLE dirty ERROR_QUIET)
  if(dirty)
    set(FS_GIT_COMMIT "${FS_GIT_COMMIT}-modified")
  endif()
endif()
set(PROJECT_VERSION ${VERSION})
configure_file(${SRC} ${DST} @ONLY)   # rewrites DST only when its text changes
