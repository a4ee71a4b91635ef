# sirvio: every target installs what is missing, configures and builds on its own.
BUILD_DIR    ?= build
BENCH_DIR    ?= build-bench
RELEASE_DIR  ?= build-release
SANITIZE_DIR ?= build-sanitize
FUZZ_DIR     ?= build-fuzz
FUZZ_RUNS    ?= 1000000
FUZZ_SECONDS ?=
JOBS         ?= $(shell nproc)
CMAKE_FLAGS  ?=
DEMO_DIR     ?= $(BUILD_DIR)/demo
DEMO_THREADS ?= $(JOBS)

.PHONY: all deps build test demo bench release sanitize fuzz slurm-check clean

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

# The apps as a user runs long jobs with them (a Monte Carlo): Release without assertions,
# in RELEASE_DIR. The default build keeps assert() and Eigen's checks on for the tests.
release: deps
	cmake -S . -B $(RELEASE_DIR) -DCMAKE_BUILD_TYPE=Release -DSIRVIO_ASSERTIONS=OFF \
	    -DSIRVIO_BUILD_TESTS=OFF -DSIRVIO_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(RELEASE_DIR) -j $(JOBS)

# Benchmarks measure the library as a user gets it: Release without assertions.
bench: deps
	cmake -S . -B $(BENCH_DIR) -DCMAKE_BUILD_TYPE=Release -DSIRVIO_ASSERTIONS=OFF -DSIRVIO_BUILD_TESTS=OFF
	cmake --build $(BENCH_DIR) -j $(JOBS)
	@for b in $(BENCH_DIR)/bench/*_bench; do echo "== $$b"; $$b; done

sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSIRVIO_SANITIZE=ON -DSIRVIO_BUILD_BENCH=OFF
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

# libFuzzer on every reader (docs/reliability.md): clang-14 with ASan and UBSan in its own
# build folder; each harness runs FUZZ_RUNS executions (or FUZZ_SECONDS seconds when set).
fuzz:
	@bash scripts/install-deps.sh --fuzz
	cmake -S . -B $(FUZZ_DIR) -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DSIRVIO_FUZZ=ON -DSIRVIO_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target sirvio_fuzz_harnesses
	FUZZ_RUNS=$(FUZZ_RUNS) FUZZ_SECONDS=$(FUZZ_SECONDS) bash scripts/run-fuzz.sh $(FUZZ_DIR)

# sirvio_mc through Slurm on a one-node cluster of this machine (scripts/slurm-local.sh, as
# root): a 4-shard feature-level Monte Carlo as a job array and a dependent merge, compared
# byte for byte with the unsharded run of the same seed (docs/eval.md "Running on Slurm").
# Not part of `make test`. The cluster stays up afterwards: scripts/slurm-local.sh down.
slurm-check: deps $(BUILD_DIR)/CMakeCache.txt
	@bash scripts/install-deps.sh --slurm
	cmake --build $(BUILD_DIR) -j $(JOBS) --target sirvio_mc
	bash scripts/slurm-check.sh $(BUILD_DIR)

clean:
	rm -rf $(BUILD_DIR) $(BENCH_DIR) $(RELEASE_DIR) $(SANITIZE_DIR) $(FUZZ_DIR)
