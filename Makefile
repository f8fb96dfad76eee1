# Thin wrapper around CMake. `make run` and `make test` do all set-up on a fresh Debian machine.
BUILD_DIR ?= build/release
JOBS      ?= $(shell nproc 2>/dev/null || echo 2)
CASE      ?= cases/caradonna-tung/collective-8.toml

# Debian packages FastWake builds against (found with find_package in CMakeLists.txt).
DEB_PACKAGES := cmake make g++ libopenmpi-dev openmpi-bin libeigen3-dev libtomlplusplus-dev libcli11-dev \
                nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev \
                libnanoflann-dev libsuitesparse-dev libhdf5-dev libassimp-dev libgmsh-dev pybind11-dev python3-dev python3-numpy \
                python3-h5py python3-matplotlib python3-vtk9

.PHONY: all deps configure build run test sanitize tsan fuzz bench clean

all: build

deps:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "Installing missing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	  else \
	    echo "Missing Debian packages:$$missing (run as root or install them)"; exit 1; \
	  fi; \
	fi

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

run: build
	$(BUILD_DIR)/solvers/fastwake run $(CASE) --out results/default
	@if [ "$(CASE)" = "cases/caradonna-tung/collective-8.toml" ]; then \
	  echo "  measured (Caradonna & Tung, NASA TM-81232, 1981): CT = 0.00459"; fi

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMake preset `sanitize`,
# build/sanitize/); any report fails its test. Leak reports from the third-party libraries only are
# suppressed (tests/sanitizers/lsan.supp says which and why).
SAN_DIR := build/sanitize
sanitize: deps
	cmake --preset sanitize
	cmake --build $(SAN_DIR) -j $(JOBS)
	cd $(SAN_DIR) && ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

# libFuzzer on every reader (CMake preset `fuzz`, clang, build/fuzz/): each target for FUZZ_TIME
# seconds from the seeds in tests/fuzz/corpus/<target>/ (new inputs go to build/fuzz/corpus/); a
# crash or sanitizer report stops with the input saved as build/fuzz/crash-<target>-*.
# FUZZ_RUNS=N instead: N executions from seed 1, the same inputs on every machine (what CI runs).
# One OpenMP thread per fuzzer: the inputs are small, and spinning barriers on a loaded machine
# once turned a 1 s input into a 20 s timeout.
FUZZ_DIR  := build/fuzz
FUZZ_TIME ?= 60
FUZZ_RUNS ?=
FUZZ_LIMIT = $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS) -seed=1,-max_total_time=$(FUZZ_TIME))
fuzz: DEB_PACKAGES += clang libomp-dev libclang-rt-dev
fuzz: deps
	cmake --preset fuzz
	cmake --build $(FUZZ_DIR) -j $(JOBS)
	@for t in case mesh polar guavlam study vtp; do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t; \
	  OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0 \
	    $(FUZZ_DIR)/fuzz/fuzz_$$t $(FUZZ_LIMIT) -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_DIR)/crash-$$t- $(FUZZ_DIR)/corpus/$$t tests/fuzz/corpus/$$t > $(FUZZ_DIR)/fuzz_$$t.log 2>&1; \
	  rc=$$?; runs=$$(sed -n 's/^stat::number_of_executed_units: *//p' $(FUZZ_DIR)/fuzz_$$t.log); \
	  echo "fuzz_$$t: $$runs executions ($(FUZZ_LIMIT)), exit $$rc"; \
	  if [ $$rc -ne 0 ]; then tail -40 $(FUZZ_DIR)/fuzz_$$t.log; exit 1; fi; \
	done

# ThreadSanitizer on the tests that exercise FastWake's OpenMP code (CMake preset `tsan`, clang
# and libomp, build/tsan/): the evaluators, the plans, the influence matrix and near field, whole
# unsteady runs and the thread-count determinism runs, two threads each. libomp's OMPT tool
# libarcher tells ThreadSanitizer about OpenMP's synchronisation; any report fails the target.
TSAN_DIR   := build/tsan
TSAN_TESTS := evaluator_test p2p_test treecode_test fmm_test plan_test share_test linear_test closed_body_test unsteady_test reliability_test
tsan: DEB_PACKAGES += clang libomp-dev libclang-rt-dev
tsan: deps
	cmake --preset tsan
	cmake --build $(TSAN_DIR) -j $(JOBS) --target fastwake $(TSAN_TESTS)
	@archer=$$(dirname $$(realpath $$(command -v clang)))/../lib/libarcher.so; \
	test -f $$archer || { echo "tsan: libarcher.so not found beside clang (libomp-dev)"; exit 1; }; \
	for t in $(TSAN_TESTS); do \
	  OMP_TOOL_LIBRARIES=$$archer OMP_NUM_THREADS=2 TSAN_OPTIONS=halt_on_error=1:ignore_noninstrumented_modules=1 \
	    $(TSAN_DIR)/tests/$$t > $(TSAN_DIR)/$$t.log 2>&1; rc=$$?; \
	  echo "$$t: $$(grep -o '[0-9]* tests\? from [0-9]* test suites\? ran' $(TSAN_DIR)/$$t.log | head -1), exit $$rc"; \
	  if [ $$rc -ne 0 ]; then tail -60 $(TSAN_DIR)/$$t.log; exit 1; fi; \
	done

bench: build
	$(BUILD_DIR)/bench/fma_peak
	$(BUILD_DIR)/bench/direct_benchmark --benchmark_min_time=0.2
	$(BUILD_DIR)/bench/operator_benchmark --benchmark_min_time=0.2
	$(BUILD_DIR)/bench/plan_reuse --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
	$(BUILD_DIR)/bench/evaluator_sweep --sizes 1e3,1e4,1e5 --geometry rotor-wake --tolerance 1e-6 --repeats 5 --json $(BUILD_DIR)/sweep.json
	bench/real_wakes.sh 25 540,900 $(BUILD_DIR)

clean:
	rm -rf build
