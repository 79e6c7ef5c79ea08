# Two commands: `make demo` and `make test`. Both create .venv and install the project into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out/demo
DEMO ?= scenarios/walk_forward.toml

.PHONY: demo test bench lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	mkdir -p $(OUT)
	$(BIN)/humanoid-rmpc run $(DEMO) --summary $(OUT)/summary.json --plot $(OUT)/figure.png \
		--rrd $(OUT)/recording.rrd

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_mpc.py
	$(BIN)/python benchmarks/bench_mpc_horizon.py
	$(BIN)/python benchmarks/bench_footstep_mpc.py
	$(BIN)/python benchmarks/bench_wbc.py
	$(BIN)/python benchmarks/bench_wbc_qp.py
	$(BIN)/python benchmarks/bench_loop.py

lint: $(STAMP)
	$(BIN)/ruff check humanoid_rmpc tests benchmarks
	$(BIN)/ruff format --check humanoid_rmpc tests benchmarks

clean:
	rm -rf $(VENV) out .pytest_cache
