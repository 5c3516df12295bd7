# meeso: one entry point for every job. `make help` lists them.
SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV        ?= .venv
PY          := $(VENV)/bin/python
BUILD       := build
NATIVE      := $(BUILD)/native
NATIVE_SAN  := $(BUILD)/native-san
TARGET_DIR  := $(BUILD)/target
FQBN        ?= arduino:sam:arduino_due_x
PORT        ?=
DURATION    ?= 600
JOBS        ?= 2
# The contract generator needs only the standard library (Python >= 3.11), no venv.
PYTHON3     ?= python3
CONTRACT_GEN := firmware/contract/generate.py
# Seconds per fuzz target (two targets, run side by side); the one-hour run: make fuzz FUZZ_S=3600.
FUZZ_S      ?= 30

APT_PACKAGES := build-essential cmake ninja-build googletest libgtest-dev \
                gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
                qemu-system-arm clang libclang-rt-14-dev python3-venv git \
                libegl1 libegl-mesa0 libgl1-mesa-dri libgl1

.PHONY: help setup apt venv native native-lib native-san test test-native test-python test-hil fuzz lint \
        target-test target-bench bench demo soak mutate firmware flash clean generate check-generated

help:
	@echo "make setup         install Debian packages + .venv (idempotent)"
	@echo "make demo          virtual-bench demo: Table 1 simulated with the firmware in the loop"
	@echo "make test          every test: generated files fresh, native gtest (+ASan/UBSan), fuzz, target (QEMU), Python, hil_tests"
	@echo "make generate      rewrite the files generated from firmware/contract/contract.toml (commit them)"
	@echo "make check-generated  fail if a committed generated file differs from the contract"
	@echo "make target-test   core on an emulated Cortex-M3, DAC sequences vs native"
	@echo "make target-bench  instructions per tick, flash and RAM of the core on Cortex-M3"
	@echo "make bench         protocol round trip, host CPU, simulator sweep timings"
	@echo "make soak DURATION=600   long 1 kHz telemetry soak on the virtual bench"
	@echo "make mutate        mutation scores: planted bugs in the firmware core, mutmut on the Python laws"
	@echo "make fuzz FUZZ_S=3600    the two libFuzzer targets side by side, FUZZ_S seconds each (default 30)"
	@echo "make firmware / make flash PORT=/dev/ttyACM0   (needs arduino-cli + the SAM core; a board)"

# ---------------------------------------------------------------- setup -----
setup: apt venv native

apt:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	else echo "Debian packages: all present"; fi

$(VENV)/.installed: requirements.txt pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q -r requirements.txt
	$(PY) -m pip install -q --no-deps -e .
	@touch $@

venv: $(VENV)/.installed

# --------------------------------------------------------------- native -----
$(NATIVE)/build.ninja: firmware/CMakeLists.txt
	cmake -S firmware -B $(NATIVE) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo

native: $(NATIVE)/build.ninja
	cmake --build $(NATIVE) -j $(JOBS)

# Only the library the bench and the simulator load (make demo needs no test binaries).
native-lib: $(NATIVE)/build.ninja
	cmake --build $(NATIVE) -j $(JOBS) --target meeso_native

$(NATIVE_SAN)/build.ninja: firmware/CMakeLists.txt
	cmake -S firmware -B $(NATIVE_SAN) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DMEESO_SANITIZE=ON

native-san: $(NATIVE_SAN)/build.ninja
	cmake --build $(NATIVE_SAN) -j $(JOBS)

# ------------------------------------------------------------- contract ----
# One source (firmware/contract/contract.toml) for modes, faults, errors, lock
# states, telemetry fields, the parameter table and the native state struct;
# the C++ header, the Python module and the docs tables are generated from it
# and committed (arduino-cli runs no generators).
generate:
	$(PYTHON3) $(CONTRACT_GEN)

check-generated:
	$(PYTHON3) $(CONTRACT_GEN) --check

# ----------------------------------------------------------------- tests ----
test: setup
	$(MAKE) check-generated
	$(MAKE) test-native
	$(MAKE) fuzz
	$(MAKE) target-test
	$(MAKE) lint
	$(MAKE) test-python
	$(MAKE) test-hil

test-native: native native-san
	ctest --test-dir $(NATIVE) --output-on-failure -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(NATIVE_SAN) --output-on-failure -j $(JOBS)

fuzz:
	firmware/fuzz/run.sh $(BUILD)/fuzz $(FUZZ_S)

target-test:
	firmware/target/run.sh test $(TARGET_DIR) $(NATIVE)

target-bench:
	firmware/target/run.sh bench $(TARGET_DIR) $(NATIVE)

lint: venv
	$(VENV)/bin/ruff check host sim hil_tests firmware/contract
	$(VENV)/bin/ruff format --check host sim hil_tests firmware/contract
	$(VENV)/bin/lint-imports --no-cache
	$(VENV)/bin/mypy

test-python: venv native
	$(PY) -m pytest -q host/tests sim/tests

test-hil: venv native
	$(PY) -m pytest -q hil_tests --junitxml=$(BUILD)/hil-junit.xml

# ---------------------------------------------------------- benchmarks ------
bench: setup
	$(PY) -m meeso.vbench.bench_protocol
	$(PY) -m meeso_sim.bench
	$(MAKE) target-bench

soak: setup
	$(PY) -m pytest -q hil_tests/test_soak.py --soak-duration $(DURATION) --timeout $$(( $(DURATION) + 300 )) -s

# Not part of `make test`: ~25 min on 2 shared cores. Both work on copies under build/mutate/.
mutate: venv native
	nice $(PY) firmware/tools/mutate_core.py --work $(BUILD)/mutate/core
	nice $(PY) host/tools/mutate_python.py --work $(BUILD)/mutate/python --max-children $(JOBS)

demo: apt venv native-lib
	$(PY) -m meeso.demo --out $(BUILD)/demo --trials 5

# ------------------------------------------------------- real hardware ------
# These need arduino-cli with the arduino:sam core installed and a board;
# they are for labs with a normal network, not for CI.
firmware:
	arduino-cli compile --fqbn $(FQBN) --build-property "compiler.cpp.extra_flags=-DMEESO_BUILD_ID=\"$$(git rev-parse --short=12 HEAD)\"" firmware

flash: firmware
	@test -n "$(PORT)" || { echo "usage: make flash PORT=/dev/ttyACM0"; exit 2; }
	$(VENV)/bin/meeso flash --port $(PORT) --fqbn $(FQBN)

clean:
	rm -rf $(BUILD)
