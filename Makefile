# swarmex: the two set-up commands. `make run` and `make test` each install
# the Debian packages that are missing, configure, build, then run.

BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps configure build run test bench clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

run: build
	./$(BUILD)/swarmex run --png $(BUILD)/default.png --out $(BUILD)/default.h5

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	./$(BUILD)/bench/trial_throughput
	./$(BUILD)/bench/study_throughput
	./$(BUILD)/bench/micro
	./$(BUILD)/bench/scaling --seconds 30 --rows 100,1000 --ceiling
	./$(BUILD)/bench/frontier_far

clean:
	rm -rf $(BUILD)
