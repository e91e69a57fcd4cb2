# The two commands of the README: `make run` and `make test`. Both install what they need first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
# ccache hits across clones in other folders (CI clones afresh each run): paths relative to here,
# and the build directory left out of the hash of debug builds.
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true

.PHONY: all deps configure build run python test sanitize-configure sanitize-test fuzz-smoke bench fuzz clean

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
# Built with clang (its UBSan also checks float-to-integer casts) and with the fuzz targets, whose
# coverage instrumentation the library then carries: `make fuzz-smoke` links them to this build.
SANITIZE_SKIP := ^($(shell grep -v '^\#' tests/sanitize_skip.txt | sed 's/[.]/[.]/g' | paste -sd'|'))$$
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1
sanitize-configure:
	@SCANFIT_SANITIZE_DEPS=1 scripts/install-deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSCANFIT_SANITIZE=ON \
	  -DSCANFIT_FUZZ=ON -DSCANFIT_BUILD_BENCH=OFF > /dev/null

sanitize-test: sanitize-configure
	@cmake --build build-asan -j$(JOBS)
	$(SANITIZE_ENV) ctest --test-dir build-asan --output-on-failure -j$(JOBS) -E '$(SANITIZE_SKIP)'

# Every fuzz target for FUZZ_SECONDS on its checked-in corpus, JOBS at a time (CI: after
# sanitize-test, whose build it reuses). Fails on any finding; the inputs found go to a scratch
# folder, the crash (if any) to build-asan/fuzz-smoke/. See fuzz/README.md.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := fuzz_geometry fuzz_ply fuzz_stl fuzz_obj fuzz_off fuzz_xyz fuzz_pcd
fuzz-smoke: sanitize-configure
	@cmake --build build-asan -j$(JOBS) --target fuzz_targets
	@FUZZ_SECONDS=$(FUZZ_SECONDS) JOBS=$(JOBS) scripts/fuzz-smoke build-asan $(FUZZ_TARGETS)

bench: build
	$(BUILD)/bin/io_bench
	$(BUILD)/bin/neighbors_bench
	$(BUILD)/bin/smooth_bench
	$(BUILD)/bin/render_bench
	$(BUILD)/bin/spline_bench

# The fuzz targets alone (clang), for long runs: fuzz/README.md.
fuzz:
	@scripts/install-deps --fuzz
	@cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSCANFIT_FUZZ=ON \
	  -DSCANFIT_BUILD_TESTS=OFF -DSCANFIT_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-fuzz -j$(JOBS) --target fuzz_targets

clean:
	rm -rf $(BUILD) build-asan build-fuzz out
