# Sweeps: the sweep file, the sweep directory and its job states, used by
# `fragsed sweep` and by the MPI driver `fragsed-mpi` (src/cli/).
target_sources(fragsed_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sweep.c)
