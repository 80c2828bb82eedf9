# The two commands of the README: `make demo` and `make test`. Both install what is missing
# (scripts/install-deps) and build first.
BUILD ?= build
SAN_BUILD ?= build-sanitize
JOBS ?= $(shell nproc)

.PHONY: all deps build test test-sanitize ci demo bench format clean fuzz

all: build

deps:
	./scripts/install-deps

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# AddressSanitizer + UndefinedBehaviorSanitizer build of the whole suite; tests whose name
# contains "Slow" (long physics runs) are left to the optimised run.
test-sanitize: deps
	cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGD_SANITIZE=ON -DGD_BUILD_BENCH=OFF
	cmake --build $(SAN_BUILD) -j$(JOBS)
	cd $(SAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j$(JOBS) -E Slow

ci: test test-sanitize

# libFuzzer targets (fuzz/) built with clang and AddressSanitizer, each run FUZZ_SECONDS on its
# seed corpus; not part of `make test`. FUZZ_TARGETS picks some (default: all).
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz:
	./scripts/install-deps --fuzz
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DGD_FUZZ=ON -DGD_BUILD_TESTS=OFF -DGD_BUILD_BENCH=OFF \
	  -DGD_NATIVE=OFF -DCMAKE_CXX_FLAGS="-fsanitize=address,fuzzer-no-link -fno-omit-frame-pointer" \
	  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address -DCMAKE_MODULE_LINKER_FLAGS=-fsanitize=address
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target gd_fuzz gd_video
	./fuzz/run-all $(FUZZ_BUILD)/bin $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# The demo needs only the tools, not the test suite: building them alone saves a third of the
# build on 2 cores (bench/RESULTS.md, "make demo").
DEMO_TOOLS = sim piv track zone validate synthclip frames
demo: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS) --target $(DEMO_TOOLS)
	./scripts/demo

bench: build
	./bench/run-all

format:
	find core sim piv tracking validate tests bench data_samples -name '*.[ch]pp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(SAN_BUILD) $(FUZZ_BUILD)
