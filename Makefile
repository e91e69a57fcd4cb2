# The two commands of the README: `make run` and `make test`. Both install what they need first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
# ccache hits across clones in other folders (CI clones afresh each run): paths relative to here,
# and the build directory left out of the hash of debug builds.
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true

.PHONY: all deps configure build run python test sanitize-test bench fuzz clean

all: build

deps:
	@scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# Only the program: a new user need not wait for the tests and benchmarks to compile.
run: configure
	@cmake --build $(BUILD) -j$(JOBS) --target scanfit_cli
	$(BUILD)/bin/scanfit pipeline out/

# The Python module alone, into $(BUILD)/python/scanfit (PYTHONPATH=$(BUILD)/python imports it); README, "Python".
python: configure
	@cmake --build $(BUILD) -j$(JOBS) --target scanfit_python

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The same suite under AddressSanitizer and UndefinedBehaviorSanitizer (CI runs it after `make test`),
# less the data-scale tests of tests/sanitize_skip.txt (see there why).
# tests/lsan.supp silences the small leaks inside Mesa's libOSMesa (pictures), and only those.
SANITIZE_SKIP := ^($(shell grep -v '^\#' tests/sanitize_skip.txt | sed 's/[.]/[.]/g' | paste -sd'|'))$$
sanitize-test: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCANFIT_SANITIZE=ON -DSCANFIT_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-asan -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j$(JOBS) -E '$(SANITIZE_SKIP)'

bench: build
	$(BUILD)/bin/io_bench
	$(BUILD)/bin/neighbors_bench
	$(BUILD)/bin/smooth_bench
	$(BUILD)/bin/render_bench
	$(BUILD)/bin/spline_bench

# libFuzzer targets, one per reader (clang); see fuzz/README.md for running them.
fuzz:
	@scripts/install-deps --fuzz
	@cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSCANFIT_FUZZ=ON \
	  -DSCANFIT_BUILD_TESTS=OFF -DSCANFIT_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-fuzz -j$(JOBS)

clean:
	rm -rf $(BUILD) build-asan build-fuzz out
