# aeroqp: the two commands a user needs are `make demo` and `make test` (see README.md).
PY       ?= python3
VENV     ?= .venv
VPY      := $(VENV)/bin/python
BUILD    := build/py
OUT      := out
JOBS     ?= 2
BUILD_REQS := scikit-build-core pybind11 cmeel-eigen cmeel-cereal proxsuite ninja
PIP_INSTALL := $(VPY) -m pip install --no-build-isolation -C build-dir=$(BUILD) -C cmake.define.AEROQP_BUILD_TESTS=ON -C cmake.define.AEROQP_BUILD_BENCH=ON -C build.tool-args=-j$(JOBS)

.PHONY: venv install demo test test-cpp test-py lint bench bench-peers dev sanitize sanitize-cpp check fuzz soak clean

$(VPY):
	$(PY) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip

venv: $(VPY)
	$(VPY) -m pip install -q $(BUILD_REQS)

# Non-isolated install with a persistent build directory: a one-file change rebuilds in seconds.
install: venv
	$(PIP_INSTALL) -q ".[test]"

demo: install
	mkdir -p $(OUT)
	$(VPY) -m aeroqp demo --plot $(OUT)/demo.png --json $(OUT)/demo.json

test: install lint test-cpp test-py

lint:
	$(VENV)/bin/ruff check .

test-cpp:
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# pytest exits 5 when it collected no tests: that is a failure here, never a pass.
test-py:
	@AEROQP_BUILD_DIR=$(BUILD) $(VENV)/bin/pytest -q; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest collected no tests: failing"; exit 1; fi; exit $$rc

bench: install
	mkdir -p $(OUT)
	$(VPY) bench/run_all.py --build-dir $(BUILD) --json $(OUT)/bench.json

# Side-by-side benchmark against Pink, mink, PlaCo, DAQP-hierarchical and EmbodiK, in its own venv (the
# peers force pin 3.8, see bench/peers/README.md); aeroqp is built into it non-isolated under build/peers.
PEERS_VENV := .venv-peers
PEERS_VPY  := $(PEERS_VENV)/bin/python
$(PEERS_VPY):
	$(PY) -m venv $(PEERS_VENV)
	$(PEERS_VPY) -m pip install -q --upgrade pip

bench-peers: $(PEERS_VPY)
	$(PEERS_VPY) -m pip install -q $(BUILD_REQS)
	$(PEERS_VPY) -m pip install -q --no-build-isolation -C build-dir=build/peers -C build.tool-args=-j$(JOBS) ".[peers]"
	$(PEERS_VENV)/bin/aeroqp bench --peers --repeats 3 --json bench/peers/results.json

# Development build: the module lands in python/aeroqp, use with PYTHONPATH=python.
dev: venv
	cmake -S . -B build/dev -G Ninja -DCMAKE_BUILD_TYPE=Release -DAEROQP_DEV_INPLACE=ON \
	  -DPython_EXECUTABLE=$(abspath $(VPY)) -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja)
	cmake --build build/dev -j$(JOBS)

# AddressSanitizer + UndefinedBehaviorSanitizer: the C++ tests, then the Python suite on an instrumented module.
ASAN_DIR := build/asan
ASAN_RT  = $(shell $(CXX) -print-file-name=libasan.so):$(shell $(CXX) -print-file-name=libubsan.so)
sanitize-cpp: venv
	cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEROQP_SANITIZE=ON \
	  -DAEROQP_BUILD_BENCH=OFF -DAEROQP_MODULE_DIR=$(abspath $(ASAN_DIR))/python/aeroqp \
	  -DPython_EXECUTABLE=$(abspath $(VPY)) -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja)
	cmake --build $(ASAN_DIR) -j$(JOBS)
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS)

# No leak check (CPython keeps memory by design); a 16 MB quarantine (default 256 MB) so the RSS-growth check
# of the short soak measures the process, not the quarantine filling up.
sanitize: sanitize-cpp
	tar -C python --exclude='_core*.so' --exclude=__pycache__ -cf - aeroqp | tar -C $(ASAN_DIR)/python -xf -
	LD_PRELOAD=$(ASAN_RT) ASAN_OPTIONS=detect_leaks=0:quarantine_size_mb=16 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  AEROQP_BUILD_DIR=$(ASAN_DIR) PYTHONPATH=$(ASAN_DIR)/python $(VENV)/bin/pytest -q -p no:cacheprovider tests

# Pre-merge check for development trees: dev build, ruff, C++ tests, the pytest suite on python/.
check: dev
	$(VENV)/bin/ruff check .
	ctest --test-dir build/dev --output-on-failure -j$(JOBS)
	PYTHONPATH=python $(VENV)/bin/pytest -q

# Fuzz campaign (not part of `make test`, takes minutes): >= FUZZ_CALLS atheris calls into the bindings, then
# tests/robustness under the hypothesis "fuzz" profile; report in out/fuzz/report.md and report.json.
FUZZ_CALLS ?= 1000000
fuzz: venv
	$(PIP_INSTALL) -q ".[test,fuzz]"
	$(VPY) bench/fuzz/run.py --calls $(FUZZ_CALLS) --out $(OUT)/fuzz

# Soak (not part of `make test`): 1e6 closed-loop steps of the GIRONA500 controller; NaN, memory, constraint
# drift and the solve-time distribution (median, p99, p99.9, max) in out/soak.json.
SOAK_STEPS ?= 1000000
soak: install
	mkdir -p $(OUT)
	$(VPY) bench/soak.py --steps $(SOAK_STEPS) --json $(OUT)/soak.json

clean:
	rm -rf build $(OUT) python/aeroqp/_core*.so
