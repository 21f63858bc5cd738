# fieldtune: one-command setup. `make run` and `make test` install what is missing first.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
FIELDTUNE := $(BUILD_DIR)/server/fieldtune

# Seconds per libFuzzer target: `make fuzz`, and the fuzz smoke stage of `make test`.
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 10

.PHONY: deps deps-bench build run test sanitize-build sanitize tsan fuzz fuzz-run bench sim clean

deps:
	@bash scripts/install-deps.sh test
	@bash scripts/install-web.sh

deps-bench:
	@bash scripts/install-deps.sh bench

build: deps
	@cmake --preset $(PRESET) >/dev/null
	@cmake --build --preset $(PRESET)

run: build
	$(FIELDTUNE) serve --db data/fieldtune.db --tokens data/tokens.txt --demo tests/data/tea_bbd_midpoint.csv \
	  $(if $(wildcard web/index.html),--web web,)

# Four stages: the release tests; the unit, API and reliability tests under ASan + UBSan (clang, build/sanitize); the
# same under ThreadSanitizer (clang, build/tsan); a fuzz smoke run of the libFuzzer targets built in build/sanitize.
test:
	@echo "==== make test [1/4]: $(PRESET) build, ctest --preset $(PRESET) ($$(date +%T)) ===="
	@$(MAKE) --no-print-directory build
	ctest --preset $(PRESET)
	@echo "==== make test [2/4]: AddressSanitizer + UndefinedBehaviorSanitizer (clang), ctest --preset sanitize ($$(date +%T)) ===="
	@$(MAKE) --no-print-directory sanitize
	@echo "==== make test [3/4]: ThreadSanitizer (clang), ctest --preset tsan ($$(date +%T)) ===="
	@$(MAKE) --no-print-directory tsan
	@echo "==== make test [4/4]: fuzz smoke, $(FUZZ_SMOKE_SECONDS) s per libFuzzer target (build/sanitize) ($$(date +%T)) ===="
	@$(MAKE) --no-print-directory fuzz-run FUZZ_SECONDS=$(FUZZ_SMOKE_SECONDS)
	@echo "==== make test: all four stages passed ($$(date +%T)) ===="

# The clang tree (build/sanitize): ASan + UBSan on every target, and the libFuzzer targets of tests/fuzz.
sanitize-build: deps
	@cmake --preset sanitize >/dev/null
	@cmake --build --preset sanitize

# Unit, API and reliability tests (labels unit, integration, reliability; not browser, sim or the timing- and
# RSS-sensitive connections and memory tests, nor the pure-Python source checks that the release stage ran) under
# ASan + UBSan.
sanitize: sanitize-build
	ctest --preset sanitize

# The same tests built with ThreadSanitizer in build/tsan (clang 16; -Wthread-safety checks the annotations), less the
# pure-Python source checks.
tsan: deps
	@cmake --preset tsan >/dev/null
	@cmake --build --preset tsan
	ctest --preset tsan

# The libFuzzer targets, FUZZ_SECONDS each; findings in build/sanitize/artifacts.
fuzz: sanitize-build
	@$(MAKE) --no-print-directory fuzz-run

fuzz-run:
	bash tests/fuzz/run.sh build/sanitize $(FUZZ_SECONDS)

bench: deps-bench build
	bash tests/bench/run.sh $(BUILD_DIR)

# The soak benchmark alone (tests/bench/soak.py): SOAK_SECONDS (default 600) at 20 trials/s plus reads.
.PHONY: soak
soak: build
	python3 tests/bench/soak.py --binary $(FIELDTUNE) --seconds $(or $(SOAK_SECONDS),600)

# The field simulator's full table (100 seeds per ground-truth family and strategy; tests/sim/), then the issue's
# criteria (exits non-zero while one fails). Builds only the simulator and the core library.
sim: deps
	@cmake --preset $(PRESET) >/dev/null
	cmake --build --preset $(PRESET) --target sim

clean:
	rm -rf build
