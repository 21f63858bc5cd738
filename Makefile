# fieldtune: one-command setup. `make run` and `make test` install what is missing first.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
FIELDTUNE := $(BUILD_DIR)/server/fieldtune

# Seconds per libFuzzer target: `make fuzz`, and the fuzz smoke stage of `make test`.
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 10

.PHONY: deps deps-bench build run test sanitize fuzz bench sim clean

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

# Three stages: the release tests, the unit and API tests under ASan + UBSan (build/sanitize), a fuzz smoke run.
test:
	@echo "==== make test [1/3]: $(PRESET) build, ctest --preset $(PRESET) ===="
	@$(MAKE) --no-print-directory build
	ctest --preset $(PRESET)
	@echo "==== make test [2/3]: AddressSanitizer + UndefinedBehaviorSanitizer, ctest --preset sanitize ===="
	@$(MAKE) --no-print-directory sanitize
	@echo "==== make test [3/3]: fuzz smoke, $(FUZZ_SMOKE_SECONDS) s per libFuzzer target ===="
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(FUZZ_SMOKE_SECONDS)
	@echo "==== make test: all three stages passed ===="

# Unit and API tests (labels unit, integration; not browser or sim) built with ASan + UBSan in build/sanitize.
sanitize: deps
	@cmake --preset sanitize >/dev/null
	@cmake --build --preset sanitize
	ctest --preset sanitize

# The libFuzzer targets of tests/fuzz (clang, build/fuzz), FUZZ_SECONDS each; findings in build/fuzz/artifacts.
fuzz: deps
	@cmake --preset fuzz >/dev/null
	@cmake --build --preset fuzz
	bash tests/fuzz/run.sh build/fuzz $(FUZZ_SECONDS)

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
