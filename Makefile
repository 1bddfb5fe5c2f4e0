# Thin wrapper over CMake/CTest. `make demo` and `make test` work on a fresh Debian machine:
# both first install missing build dependencies (scripts/install-deps.sh, a no-op when present).
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps build pgo install test test-release test-asan fuzz demo demo-tube bench bench-scale bench-mpi clean

all: build

deps:
	@sh scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

# The tubenet command built with profile-guided optimization in $(PGO_BUILD) (scripts/pgo_build.sh: an
# instrumented build, a training run of bench/pgo_training.ini, the optimized build; about a minute more than
# `make build`; 6-11 % faster on the bench films, bitwise the same results).
PGO_BUILD ?= build-pgo
pgo: deps
	@sh scripts/pgo_build.sh $(PGO_BUILD) $(JOBS)

# The command, the libraries, the headers, tubenet.pc and the Python package under PREFIX (Debian's python3
# then imports tubenet from PREFIX/lib/python3.X/dist-packages).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# Release build + every test, then the unit tests again under AddressSanitizer + UBSan.
test: test-release test-asan

test-release: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DTUBENET_SANITIZE=ON -DTUBENET_OPENMP=OFF >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -L unit

# Every file reader against seeded mutations under AddressSanitizer + UBSan, bounded in time
# (FUZZ_ITERATIONS mutated files or FUZZ_SECONDS, whichever ends first; FUZZ_SEED picks the stream).
FUZZ_ITERATIONS ?= 200000
FUZZ_SECONDS    ?= 300
FUZZ_SEED       ?= $(shell date +%s)
fuzz: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DTUBENET_SANITIZE=ON -DTUBENET_OPENMP=OFF >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS) --target fuzz_readers
	$(ASAN_BUILD)/tests/fuzz_readers tests/data/hostile $(FUZZ_ITERATIONS) $(FUZZ_SECONDS) $(FUZZ_SEED)

demo: build
	@sh scripts/demo.sh $(BUILD)/tubenet results/demo

# The earlier demo: a buckled (10,10) tube released in NVE (bending, buckling, energy conservation).
demo-tube: build
	@sh scripts/demo_tube.sh $(BUILD)/tubenet results/demo-tube

bench: build
	$(BUILD)/bench/bench_intra
	sh bench/bench_film.sh $(BUILD)/tubenet

bench-scale: build
	sh bench/bench_scale.sh $(BUILD)/tubenet

bench-mpi: build
	sh bench/bench_mpi.sh $(BUILD)/tubenet

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(PGO_BUILD)
