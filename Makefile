# sirvio: every target installs what is missing, configures and builds on its own.
BUILD_DIR    ?= build
BENCH_DIR    ?= build-bench
SANITIZE_DIR ?= build-sanitize
JOBS         ?= $(shell nproc)
CMAKE_FLAGS  ?=
DEMO_DIR     ?= $(BUILD_DIR)/demo
DEMO_THREADS ?= $(JOBS)

.PHONY: all deps build test demo bench sanitize clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DSIRVIO_ASSERTIONS=ON $(CMAKE_FLAGS)

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The main job until the back-ends land: render the fixed 12000 m -> 200 m canyon descent,
# run the front-end on it and measure its tracks against the truth, and tile a contact sheet.
# DEMO_DIR is build output: every run rewrites it.
demo: build
	$(BUILD_DIR)/apps/sirvio_sim --config config/canyon_descent.yaml --seed 7 \
	    --out $(DEMO_DIR)/descent --threads $(DEMO_THREADS) --overwrite
	$(BUILD_DIR)/apps/sirvio_track --dataset $(DEMO_DIR)/descent --out $(DEMO_DIR)/tracks \
	    --config config/mahd.yaml --truth_config config/canyon_descent.yaml --draw_every 100 \
	    --overwrite
	/usr/bin/python3 scripts/contact_sheet.py --dataset $(DEMO_DIR)/descent \
	    --out $(DEMO_DIR)/contact_sheet.png --overwrite
	@echo "demo: dataset $(DEMO_DIR)/descent, tracks $(DEMO_DIR)/tracks, sheet $(DEMO_DIR)/contact_sheet.png"

# Benchmarks measure the library as a user gets it: Release without assertions.
bench: deps
	cmake -S . -B $(BENCH_DIR) -DCMAKE_BUILD_TYPE=Release -DSIRVIO_ASSERTIONS=OFF -DSIRVIO_BUILD_TESTS=OFF
	cmake --build $(BENCH_DIR) -j $(JOBS)
	@for b in $(BENCH_DIR)/bench/*_bench; do echo "== $$b"; $$b; done

sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSIRVIO_SANITIZE=ON -DSIRVIO_BUILD_BENCH=OFF
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD_DIR) $(BENCH_DIR) $(SANITIZE_DIR)
