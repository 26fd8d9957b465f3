# The simulation core: one library, fragsed_core, that every command and test
# links.  src/analysis/ and src/sweep/ add their sources to it.  Its objects
# are position-independent and hidden by default, so that the same objects
# make the installed libfragsed.a and libfragsed.so (cmake/install.cmake),
# whose exports are exactly the FS_API functions of include/fragsed.h.
add_library(fragsed_core STATIC
  error.c
  fault.c
  lock.c
  dtoa.c
  params.c
  rotation.c
  lattice.c
  fragment.c
  fragment_offlattice.c
  settle_lattice.c
  sdd.c
  sdd3.c
  sdd2.c
  sdd_parallel.c
  cluster.c
  deposit.c
  observe.c
  checkpoint.c
  parse.c
  options.c
  xyz.c
  vtk.c
  model.c
  model_lattice.c
  model_offlattice.c
  dustfree.c
  util.c
  run.c
  api.c
)
set_target_properties(fragsed_core PROPERTIES POSITION_INDEPENDENT_CODE ON
                      C_VISIBILITY_PRESET hidden)
target_include_directories(fragsed_core PUBLIC
  ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
# (the parallel deposition's workers are POSIX threads: src/sdd_parallel.c)
find_package(Threads REQUIRED)
target_link_libraries(fragsed_core PUBLIC ZLIB::ZLIB m Threads::Threads)
add_dependencies(fragsed_core fs_version)
if(OpenMP_C_FOUND)
  target_link_libraries(fragsed_core PUBLIC OpenMP::OpenMP_C)
  target_compile_definitions(fragsed_core PUBLIC FS_HAVE_OPENMP=1)
endif()
