# A thin front over CMake: make demo | test | bench | chapter-quick | chapter | clean.
BUILD      ?= build
ASAN_BUILD ?= build-asan
UBSAN_BUILD ?= build-ubsan-clang
TSAN_BUILD ?= build-tsan
NATIVE_BUILD ?= build-native
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps build install demo test test-release test-asan test-ubsan-clang test-native test-tsan format format-check bench fuzz chapter-quick chapter validate clean

all: build

deps:
	@scripts/deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

# Install the commands, libfragsed.so and libfragsed.a, fragsed.h, fragsed.pc
# and the CMake package under PREFIX (cmake --install; docs/api.md).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The built-in default job: the 3D off-lattice model on its defaults (fragsed run
# with no parameters: L = 48, ell = 8, N = 60000, 60 cycles).  Builds only the
# command, quietly: the configure and build output goes to $(BUILD)/demo-build.log
# and is shown only when the build fails.  DEMO_ARGS: more options for the run.
demo: deps
	@mkdir -p $(BUILD)
	@printf 'make demo: building %s/fragsed ... ' '$(BUILD)'
	@{ cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release && \
	   cmake --build $(BUILD) -j $(JOBS) --target fragsed -- --no-print-directory; \
	 } >$(BUILD)/demo-build.log 2>&1 || \
	 { echo failed; cat $(BUILD)/demo-build.log; \
	   echo "make demo: the build failed; its output is above (and in $(BUILD)/demo-build.log)"; \
	   exit 1; }
	@echo done
	@rm -rf demo
	@$(BUILD)/fragsed run --out demo $(DEMO_ARGS)

# All tests: in the release build, under AddressSanitizer + UBSan (gcc), and
# under clang's UBSan with float-cast-overflow (which gcc does not check); then
# the golden test on a -march=native build.
test: test-release test-asan test-ubsan-clang test-native

test-release: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFS_SANITIZE=ON >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS)

test-ubsan-clang: deps
	@if command -v clang >/dev/null 2>&1; then \
	  CC=clang cmake -S . -B $(UBSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFS_SANITIZE=ubsan >/dev/null && \
	  cmake --build $(UBSAN_BUILD) -j $(JOBS) && \
	  ctest --test-dir $(UBSAN_BUILD) --output-on-failure -j $(JOBS); \
	else echo "make: clang not found (Debian: clang): the clang UBSan lane is skipped"; fi

# The same bytes from a build for this machine's own instruction set
# (-march=native: FMA, AVX2, AVX-512 where it has them): the golden test on
# that build (CMakeLists.txt says why vectorisation is off).
test-native: deps
	@cmake -S . -B $(NATIVE_BUILD) -DCMAKE_BUILD_TYPE=Release -DFS_TESTS=OFF -DCMAKE_C_FLAGS=-march=native >/dev/null
	@cmake --build $(NATIVE_BUILD) -j $(JOBS) --target fragsed
	bash tests/cmd/golden.sh $(NATIVE_BUILD)/fragsed

# ThreadSanitizer (clang, its OpenMP runtime and the Archer tool) on the
# parallel deposition: its unit test and the command-level comparison of
# thread counts.  Not part of make test (slow).
test-tsan: deps
	@command -v clang >/dev/null 2>&1 || { echo "make: test-tsan needs clang (Debian: clang, libomp-dev)"; exit 1; }
	@CC=clang cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFS_SANITIZE=thread >/dev/null
	@cmake --build $(TSAN_BUILD) -j $(JOBS) --target fragsed test_sdd_parallel test_deposit
	ctest --test-dir $(TSAN_BUILD) --output-on-failure -R '^(test_sdd_parallel|test_deposit|parallel)$$'

# The layout of the C sources (.clang-format): format rewrites them, format-check
# (run by .ci/run) fails on any difference.
FORMAT_FILES = $(shell git ls-files '*.c' '*.h' '*.inc' 2>/dev/null)
format:
	clang-format -i $(FORMAT_FILES)
format-check:
	@if command -v clang-format >/dev/null 2>&1; then \
	  clang-format --dry-run -Werror $(FORMAT_FILES) && echo "format-check: $(words $(FORMAT_FILES)) files follow .clang-format"; \
	else echo "make: clang-format not found (Debian: clang-format): the format check is skipped"; fi

# A fuzzing campaign (clang's libFuzzer, ASan + UBSan): FUZZ_SECONDS per target,
# starting from fuzz/corpus; crash inputs land in fuzz/crashes/TARGET/, where
# make test replays them (fuzz/README.md).
fuzz: deps
	@CC=clang cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFS_FUZZ=ON -DFS_TESTS=OFF >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS)
	fuzz/campaign.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

bench: build
	bench/run.sh $(BUILD)

# The chapter's results (examples/chapter/README.md): every example's sweep,
# fragsed analyze and fragsed compare against its expected.tsv; a table per
# example, exit status 1 on a miss.  Rerunning resumes (finished runs are kept,
# in chapter-quick/ and chapter-full/).  chapter-quick: every example in under
# 15 minutes on 2 cores; chapter (full size): about 3 hours on 2 idle cores
# (docs/results.md).  validate is the old name of chapter.
chapter-quick: build
	FRAGSED=$(BUILD)/fragsed examples/chapter/run.sh quick

chapter: build
	FRAGSED=$(BUILD)/fragsed examples/chapter/run.sh full

validate: chapter

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(UBSAN_BUILD) $(TSAN_BUILD) $(FUZZ_BUILD) $(NATIVE_BUILD)
