# The two README commands: `make demo` and `make test`. Each installs what is missing (Debian
# packages via apt-get, sudo when not root; a .venv with the package and its test extras), then runs.
# A second run skips what is done; C++ changes rebuild incrementally (persistent build directory).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := .make
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
SYS_PKGS := g++ libeigen3-dev libgtest-dev
CORE_SRC := $(shell find cpp -name '*.h' -o -name '*.cpp') CMakeLists.txt pyproject.toml
CPP_TEST_SRC := $(wildcard tests/cpp/*.cpp tests/cpp/*.h)
BUILD_TOOLS := scikit-build-core pybind11 cmake ninja

.PHONY: demo test test-cpp test-python validate bench clean install

demo: $(STAMP)/install
	$(PY) -m sphimpact run parkes --out results/parkes
	@echo "demo: figures in results/parkes/ (hinge_travel.png, tip_deflection.png, final_shape.png," \
	  "bending_moment.png, shear_strain.png, energies.png, plastic_strain_map.png);" \
	  "numbers in results/parkes/summary.json; fields in results/parkes/results.h5 (+ .xdmf for ParaView)"

test: test-cpp test-python

test-cpp: $(STAMP)/cpp-tests
	$(VENV)/bin/ctest --test-dir build/cpp-tests --output-on-failure

test-python: $(STAMP)/install
	$(PY) -m pytest -m "not validate" -q

validate: $(STAMP)/install
	$(PY) -m pytest -m validate -q

# The benchmark suite (benchmarks/bench.py): writes benchmarks/bench.json, prints a table and rewrites
# the table of docs/performance.md from it. Run it alone on the machine. The PySPH comparison uses the
# system's python3-pysph if present.
bench: $(STAMP)/install
	OPENBLAS_NUM_THREADS=1 $(PY) benchmarks/bench.py --reps 5 --out benchmarks/bench.json
	$(PY) benchmarks/performance_table.py
	OPENBLAS_NUM_THREADS=1 $(PY) benchmarks/sweep_bench.py --reps 3

install: $(STAMP)/install

$(STAMP)/sysdeps:
	@mkdir -p $(STAMP)
	@missing=""; for p in $(SYS_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  $(SUDO) apt-get update -q && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q $$missing; \
	fi
	@touch $@

$(PY):
	python3 -m venv $(VENV)

$(STAMP)/build-tools: | $(PY)
	@mkdir -p $(STAMP)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(BUILD_TOOLS)
	@touch $@

# Editable install without build isolation: the build directory (build/<wheel tag>) keeps its
# CMake cache between runs, so only what changed is recompiled.
$(STAMP)/install: $(STAMP)/sysdeps $(STAMP)/build-tools $(CORE_SRC)
	$(PY) -m pip install -q --no-build-isolation -e ".[test]" \
	  --config-settings=cmake.define.SPHIMPACT_ARCH_NATIVE=ON
	@touch $@

$(STAMP)/cpp-tests: $(STAMP)/sysdeps $(STAMP)/build-tools $(CORE_SRC) $(CPP_TEST_SRC)
	$(VENV)/bin/cmake -S . -B build/cpp-tests -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja) \
	  -DSPHIMPACT_BUILD_TESTS=ON -DSPHIMPACT_ARCH_NATIVE=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
	$(VENV)/bin/cmake --build build/cpp-tests
	@touch $@

clean:
	rm -rf build $(STAMP) results
