# Two commands do all set-up on a fresh machine (README "Quick start"):
#   make figures   regenerate every table and figure: notebooks whose full run takes minutes run at
#                  full scale into figures/; those whose full run takes hours run in small mode
#                  (into runs/small/) unless FULL=true
#   make test      run the unit tests and every notebook in small mode (what CI runs)
VENV ?= .venv
PY := $(VENV)/bin/python
FULL ?= false
# Notebooks cheap enough to run at full scale by default. None at present: 00's gate pools ten sampling
# seeds per maze (81 min on 2 cores here; `make quality` runs that part alone, resumably).
QUICK_NOTEBOOKS :=
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9]*.ipynb))
export MUJOCO_GL ?= egl

.PHONY: setup figures test bench quality lock clean

$(VENV)/.installed: environment.lock pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r environment.lock
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	touch $@

setup: $(VENV)/.installed

figures: setup
	@mkdir -p runs/executed
	@for nb in $(NOTEBOOKS); do \
	  small=true; case " $(QUICK_NOTEBOOKS) " in *" $$nb "*) small=false;; esac; \
	  [ "$(FULL)" = true ] && small=false; \
	  echo "== $$nb (small=$$small)"; \
	  $(VENV)/bin/papermill --cwd notebooks $$nb runs/executed/$$(basename $$nb) -p small $$small || exit 1; \
	done

test: setup
	$(PY) -m pytest --nbmake tests notebooks

bench: setup
	$(PY) scripts/bench.py

quality: setup
	$(PY) -m mctd gate

lock:
	PATH=$(CURDIR)/$(VENV)/bin:$$PATH bash scripts/lock.sh

clean:
	rm -rf runs .pytest_cache
