# The two commands that matter: `make run` (the whole learning loop) and `make test`.
# Both create or reuse .venv by themselves.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# torch first, pinned to a release whose CPU build lies on this project's machines; elsewhere pip
# picks the platform's default build of the same release. Override: make TORCH_SPEC='torch==2.x'.
TORCH_SPEC ?= torch==2.13.0
RUN_DIR ?= runs/latest
export SDL_VIDEODRIVER ?= dummy
export MPLBACKEND ?= Agg

.PHONY: run test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q "$(TORCH_SPEC)"
	$(VENV)/bin/pip install -q -e ".[dev,distributed]"
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/msl-learn run --out $(RUN_DIR) $(ARGS)

# Two workers, whole files each, in file order: the two slow acceptance files start first, one per
# core, and the rest of the suite fills in behind them.
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder $(ARGS)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# The benchmarks need mpe2, whose pygame-ce replaces pygame: they get a venv of their own.
BENCH_VENV := .venv-bench
$(BENCH_VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(BENCH_VENV)
	$(BENCH_VENV)/bin/pip install -q "$(TORCH_SPEC)"
	$(BENCH_VENV)/bin/pip install -q -e ".[dev,bench]"
	$(BENCH_VENV)/bin/pip install -q --force-reinstall --no-deps pygame-ce
	touch $(BENCH_VENV)/.installed

# Every benchmark in turn (about 45 minutes on 2 cores; each prints its own command and ratios).
bench: $(BENCH_VENV)/.installed
	$(BENCH_VENV)/bin/python bench/env_throughput.py
	$(BENCH_VENV)/bin/python bench/record_demos.py
	$(BENCH_VENV)/bin/python bench/attention_cost.py
	$(BENCH_VENV)/bin/python bench/segmentation.py
	$(BENCH_VENV)/bin/python bench/module_training.py
	$(BENCH_VENV)/bin/python bench/flat_baseline.py
	$(BENCH_VENV)/bin/python bench/reuse.py
	$(BENCH_VENV)/bin/python bench/option_state.py
	$(BENCH_VENV)/bin/python bench/two_cores.py --loop

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
