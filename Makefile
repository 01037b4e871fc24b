# The two README commands: `make demo` and `make test`. Each installs what is missing (Debian
# packages via apt-get, sudo when not root; a .venv with the package and its test and mesh extras), then runs.
# A second run skips what is done; C++ changes rebuild incrementally (persistent build directory).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := .make
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
# Open MPI: one run over several ranks (the core's distributed/; the build leaves it out where MPI is missing).
SYS_PKGS := g++ libeigen3-dev libgtest-dev openmpi-bin libopenmpi-dev
CORE_SRC := $(shell find cpp -name '*.h' -o -name '*.cpp') CMakeLists.txt pyproject.toml
CPP_TEST_SRC := $(wildcard tests/cpp/*.cpp tests/cpp/*.h)
BUILD_TOOLS := scikit-build-core pybind11 cmake ninja

.PHONY: demo test test-cpp test-python validate bench sanitize sanitize-quick sanitize-cpp sanitize-cpp-quick \
  sanitize-python sanitize-python-quick clean install

demo: $(STAMP)/install
	$(PY) -m sphimpact run parkes --out results/parkes
	@echo "demo: figures in results/parkes/ (hinge_travel.png, tip_deflection.png, final_shape.png," \
	  "bending_moment.png, shear_strain.png, energies.png, plastic_strain_map.png, residual_curvature.png);" \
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

# `make sanitize`: the C++ tests and a short run of every case (tests/sanitize/run_cases.py) against
# the core built with AddressSanitizer and UndefinedBehaviorSanitizer; any report fails the target
# (the test binary also checks for leaks). `make sanitize-quick` is the subset meant for CI. One build
# directory holds the test binary and the Python module, so the instrumented core compiles once.
# Without MPI (SPHIMPACT_MPI=OFF): Open MPI's own allocations would read as leaks to LeakSanitizer.
# Build time is most of the cost, hence -Og, line tables only (-g1) and -UEIGEN_STRONG_INLINE: CMake
# puts the flags after the target's definitions, so this cancels CMakeLists.txt's forced inlining of
# Eigen, which is there for speed and makes the instrumented translation units very slow to compile.
SAN_BUILD := build/sanitize
SAN_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
SAN_CXXFLAGS := $(SAN_FLAGS) -UEIGEN_STRONG_INLINE
SAN_ENV := UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 OMP_WAIT_POLICY=passive
# Two tests at a time, with OpenMP threads that sleep rather than spin when they outnumber the cores.
# Left out of the quick variant: the one long C++ test, a long run of beam code the others cover.
SAN_CPP_SLOW := FibreBeam.FirstNaturalFrequencyWithAndWithoutTipMass

sanitize: sanitize-cpp sanitize-python

sanitize-quick: sanitize-cpp-quick sanitize-python-quick

sanitize-cpp: $(STAMP)/sanitize-build
	$(SAN_ENV) $(VENV)/bin/ctest --test-dir $(SAN_BUILD) --output-on-failure -j2

sanitize-cpp-quick: $(STAMP)/sanitize-build
	$(SAN_ENV) $(VENV)/bin/ctest --test-dir $(SAN_BUILD) --output-on-failure -j2 -E '^($(SAN_CPP_SLOW))$$'

sanitize-python: $(STAMP)/sanitize-build $(STAMP)/install
	$(PY) tests/sanitize/run_cases.py --build $(SAN_BUILD) --out $(SAN_BUILD)/cases

sanitize-python-quick: $(STAMP)/sanitize-build $(STAMP)/install
	$(PY) tests/sanitize/run_cases.py --build $(SAN_BUILD) --out $(SAN_BUILD)/cases --quick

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
	$(PY) -m pip install -q --no-build-isolation -e ".[test,mesh,mpi]" \
	  --config-settings=cmake.define.SPHIMPACT_ARCH_NATIVE=ON
	@touch $@

$(STAMP)/cpp-tests: $(STAMP)/sysdeps $(STAMP)/build-tools $(CORE_SRC) $(CPP_TEST_SRC)
	$(VENV)/bin/cmake -S . -B build/cpp-tests -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja) \
	  -DSPHIMPACT_BUILD_TESTS=ON -DSPHIMPACT_ARCH_NATIVE=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
	$(VENV)/bin/cmake --build build/cpp-tests
	@touch $@

$(STAMP)/sanitize-build: $(STAMP)/sysdeps $(STAMP)/build-tools $(CORE_SRC) $(CPP_TEST_SRC) Makefile
	$(VENV)/bin/cmake -S . -B $(SAN_BUILD) -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja) \
	  -DSPHIMPACT_BUILD_TESTS=ON -DSPHIMPACT_BUILD_PYTHON=ON -DSPHIMPACT_MPI=OFF -DPython_EXECUTABLE=$(abspath $(PY)) \
	  -Dpybind11_DIR="$$($(PY) -m pybind11 --cmakedir)" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS=$(SAN_CXXFLAGS)" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-Og -g1 -DNDEBUG" > /dev/null
	$(VENV)/bin/cmake --build $(SAN_BUILD)
	@touch $@

clean:
	rm -rf build $(STAMP) results
