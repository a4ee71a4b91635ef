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

# The main job: render the last DEMO_START_ALTITUDE m of the fixed canyon descent (3560 m ->
# 200 m, 60 s, 601 images; 12000 renders the whole 12000 m descent, about 4x longer), run
# the front-end once and, on its FrameTracks, the EKF and the sliding-window smoother with
# range features and the visual-only EKF from the paper's perturbed initial state; print the
# summary table and write the plots to DEMO_DIR/run/plots.
# DEMO_DIR is build output: every run rewrites it.
DEMO_START_ALTITUDE ?= 3560
DEMO_SEED     ?= 7
demo: build
	$(BUILD_DIR)/apps/sirvio_sim --config config/canyon_descent.yaml --seed $(DEMO_SEED) \
	    --out $(DEMO_DIR)/descent --threads $(DEMO_THREADS) --overwrite \
	    --set sim.trajectory.start_altitude=$(DEMO_START_ALTITUDE)
	$(BUILD_DIR)/apps/sirvio_run --dataset $(DEMO_DIR)/descent --config config/mahd.yaml \
	    --estimators ekf:range_feature,sliding:range_feature,ekf:none --init perturbed \
	    --seed $(DEMO_SEED) --out $(DEMO_DIR)/run --plots --overwrite
	@echo "demo: dataset $(DEMO_DIR)/descent, results $(DEMO_DIR)/run, plots $(DEMO_DIR)/run/plots"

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
