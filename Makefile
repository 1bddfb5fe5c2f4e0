# Thin wrapper over CMake/CTest. `make demo` and `make test` work on a fresh Debian machine:
# both first install missing build dependencies (scripts/install-deps.sh, a no-op when present).
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps build test test-release test-asan demo demo-tube bench clean

all: build

deps:
	@sh scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

# Release build + every test, then the unit tests again under AddressSanitizer + UBSan.
test: test-release test-asan

test-release: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DTUBENET_SANITIZE=ON -DTUBENET_OPENMP=OFF >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -L unit

demo: build
	@sh scripts/demo.sh $(BUILD)/tubenet results/demo

# The earlier demo: a buckled (10,10) tube released in NVE (bending, buckling, energy conservation).
demo-tube: build
	@sh scripts/demo_tube.sh $(BUILD)/tubenet results/demo-tube

bench: build
	$(BUILD)/bench/bench_intra
	sh bench/bench_film.sh $(BUILD)/tubenet

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
