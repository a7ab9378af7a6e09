VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: install reproduce record test lint typecheck bench clean

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

reproduce: $(STAMP)
	$(VENV)/bin/heliafc reproduce --out results

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks

typecheck: $(STAMP)
	$(VENV)/bin/mypy

# The suite includes one quick smoke run of `heliafc bench --quick` (tests/test_bench.py).
# One pytest worker per core, each test file on one worker (its fixtures built once); most
# of a first run is numba compiling the kernels, which the workers share through the cache.
test: $(STAMP) lint typecheck
	$(PY) -m pytest -q -n auto --dist loadfile

bench: $(STAMP)
	$(VENV)/bin/heliafc bench

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache

record: reproduce
	$(PY) -m heliafc.experiments.paper.record results docs/reproduction.md
	$(PY) -m heliafc.experiments.paper.hypotheses docs/reproduction.md
	$(PY) -m heliafc.experiments.paper.studies docs/studies.md
	$(PY) -m heliafc.experiments.paper.real_air docs/studies.md
	$(PY) -m heliafc.experiments.feedback_study docs/model.md
	$(PY) -m heliafc.experiments.reference_tables docs
	$(PY) -m heliafc.experiments.compare.record docs/baselines.md --out results/compare
	$(PY) -m heliafc.experiments.flight_modes docs/flight-modes.md --no-progress
	$(PY) -m heliafc.cli.schema --write

# Servos and the applied inputs fed back (seconds): rewrites the block of docs/model.md.
.PHONY: devices-record
devices-record: $(STAMP)
	$(PY) -m heliafc.experiments.feedback_study docs/model.md

# The 1000-run, gust and 10000-run campaigns (about 15 minutes): rewrites the blocks of
# docs/montecarlo.md.
.PHONY: montecarlo-record
montecarlo-record: $(STAMP)
	$(PY) -m heliafc.experiments.campaign.record docs/montecarlo.md

# The step cost of the gymnasium environment: rewrites its block of docs/ecosystem.md.
.PHONY: gym-record
gym-record: $(STAMP)
	$(PY) -m heliafc.experiments.bench.gym_stage docs/ecosystem.md

# The slow benchmark (every stage, several minutes): rewrites the blocks of docs/benchmarks.md.
.PHONY: bench-record
bench-record: $(STAMP)
	$(VENV)/bin/heliafc bench --record docs/benchmarks.md --out results/bench.json --no-progress
