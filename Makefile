# The two commands of the README: `make demo` and `make test`. Both install what is missing
# (scripts/install-deps) and build first.
BUILD ?= build
SAN_BUILD ?= build-sanitize
JOBS ?= $(shell nproc)

.PHONY: all deps build test test-sanitize ci demo bench format clean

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

demo: build
	./scripts/demo

bench: build
	./bench/run-all

format:
	find core sim piv tracking validate tests bench data_samples -name '*.[ch]pp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(SAN_BUILD)
