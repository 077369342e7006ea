# Two commands do all set-up on a fresh machine (README "Quick start"):
#   make figures   rebuild every table and figure from the committed episode stores into runs/ and
#                  compare each table with the committed figures/ (one line per table); writes
#                  nothing tracked. FULL=true also runs the episodes the tables lack (hours, resumable);
#                  EXECUTOR=ray plays them on Ray workers (WORKERS=N, RAY_ADDRESS=host:port; README)
#   make test      run the unit tests and every notebook at its defaults (what CI runs)
#   make publish   rebuild into the tracked figures/ (with executed copies figures/<notebook>.ipynb)
VENV ?= .venv
PY := $(VENV)/bin/python
FULL ?= false
EXECUTOR ?= sequential
WORKERS ?=
RAY_ADDRESS ?=
# the notebook parameters of the executor, for notebooks that run sweeps (01-05)
SWEEP_FLAGS = -p executor $(EXECUTOR) $(if $(WORKERS),-p workers $(WORKERS)) $(if $(RAY_ADDRESS),-p ray_address $(RAY_ADDRESS))
# CPU-only machines on plain PyPI: `make setup TORCH_INDEX=<PyTorch's CPU wheel index URL>` installs
# torch's CPU build instead of the default CUDA build and its ~17 nvidia/triton packages.
TORCH_INDEX ?=
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9]*.ipynb))
export MUJOCO_GL ?= egl

.PHONY: setup figures publish test bench gate models lock clean

$(VENV)/.installed: environment.lock pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check $(if $(TORCH_INDEX),--extra-index-url $(TORCH_INDEX)) -r environment.lock
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	touch $@

setup: $(VENV)/.installed

figures: setup
	$(PY) scripts/verify_figures.py $(if $(filter true,$(FULL)),--run-missing) -- $(SWEEP_FLAGS)

publish: setup
	@for nb in $(NOTEBOOKS); do \
	  name=$$(basename $$nb .ipynb); echo "== $$nb"; \
	  flags=$$(grep -q '"executor = ' $$nb && echo "$(SWEEP_FLAGS)"); \
	  $(VENV)/bin/papermill --cwd notebooks $$nb figures/$$name.ipynb -p publish true -p run_missing $(FULL) $$flags || exit 1; \
	done
	@echo "tables and figures: figures/<notebook>/ (*.md, *.csv, *.png); executed notebooks: figures/<notebook>.ipynb"
	@ls figures/*/*.md

test: setup
	$(PY) -m pytest --nbmake tests notebooks

bench: setup
	$(PY) scripts/bench.py

gate: setup
	$(PY) -m mctd gate

models: setup
	PATH=$(CURDIR)/$(VENV)/bin:$$PATH bash scripts/train_cpu_models.sh

lock:
	PATH=$(CURDIR)/$(VENV)/bin:$$PATH bash scripts/lock.sh

clean:
	rm -rf runs .pytest_cache
