# fieldtune: one-command setup. `make run` and `make test` install what is missing first.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
FIELDTUNE := $(BUILD_DIR)/server/fieldtune

.PHONY: deps deps-bench build run test bench clean

deps:
	@bash scripts/install-deps.sh test
	@bash scripts/install-web.sh

deps-bench:
	@bash scripts/install-deps.sh bench

build: deps
	@cmake --preset $(PRESET) >/dev/null
	@cmake --build --preset $(PRESET)

run: build
	$(FIELDTUNE) analyze tests/data/tea_bbd.csv \
	  --factor omega:2.62:3.39 --factor theta:140:170 --factor lM:40:58 \
	  --response success --format text

test: build
	ctest --preset $(PRESET)

bench: deps-bench build
	bash tests/bench/run.sh $(BUILD_DIR)

clean:
	rm -rf build
