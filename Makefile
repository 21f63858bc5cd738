# fieldtune: one-command setup. `make run` and `make test` install what is missing first.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
FIELDTUNE := $(BUILD_DIR)/server/fieldtune

.PHONY: deps deps-bench build run test bench sim clean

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

test: build
	ctest --preset $(PRESET)

bench: deps-bench build
	bash tests/bench/run.sh $(BUILD_DIR)

# The soak benchmark alone (tests/bench/soak.py): SOAK_SECONDS (default 600) at 20 trials/s plus reads.
.PHONY: soak
soak: build
	python3 tests/bench/soak.py --binary $(FIELDTUNE) --seconds $(or $(SOAK_SECONDS),600)

# The field simulator's full table (100 seeds per ground truth and strategy; tests/sim/).
sim: build
	cmake --build --preset $(PRESET) --target sim

clean:
	rm -rf build
