# Benchmarks are not tests: `make bench` runs them (bench/run.sh) and prints figures.
add_executable(bench_phases bench_phases.c)
target_link_libraries(bench_phases PRIVATE fragsed_core)
add_executable(bench_offrag bench_offrag.c)
target_link_libraries(bench_offrag PRIVATE fragsed_core)
add_executable(bench_xyz bench_xyz.c)
target_link_libraries(bench_xyz PRIVATE fragsed_core)
add_executable(bench_commit bench_commit.c)
target_link_libraries(bench_commit PRIVATE fragsed_core)
