# Benchmarks are not tests: `make bench` runs them and prints figures.
