# hrc_drake: `make run` sets everything up and runs the main experiment; `make test` runs the tests.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
HRC := $(VENV)/bin/hrc-drake
STAMP := $(VENV)/.installed
MAIN_EXPERIMENT ?= sanding-manual-auto
RUN_DIR ?= runs/$(MAIN_EXPERIMENT)
# Debian packages: open3d links libusb-1.0; graphviz renders the diagrams; chromium runs the
# browser test of the Meshcat replay page.
DEB_PACKAGES := libusb-1.0-0 graphviz chromium

.PHONY: install run test bench reproduce models diagrams clean system-deps

install: $(STAMP)

system-deps:
	@missing=""; \
	ldconfig -p | grep -q 'libusb-1.0.so.0' || missing="$$missing libusb-1.0-0"; \
	command -v dot >/dev/null || missing="$$missing graphviz"; \
	command -v chromium >/dev/null || missing="$$missing chromium"; \
	if [ -n "$$missing" ]; then \
	  echo "[install] Debian packages needed:$$missing"; \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null \
	      || { echo "[install] ERROR: apt-get could not install:$$missing"; exit 1; }; \
	  elif command -v sudo >/dev/null && command -v apt-get >/dev/null; then \
	    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null \
	      || { echo "[install] ERROR: sudo apt-get could not install:$$missing"; exit 1; }; \
	  else \
	    echo "[install] ERROR: cannot install:$$missing (need root or sudo with apt-get). Install them and re-run."; exit 1; \
	  fi; \
	else echo "[install] Debian packages present: $(DEB_PACKAGES)"; fi

$(STAMP): pyproject.toml | system-deps
	@py=$$(command -v python3.11 || command -v python3); \
	ver=$$($$py -c 'import sys; print("%d.%d" % sys.version_info[:2])'); \
	if [ "$$ver" != "3.11" ]; then echo "[install] ERROR: Python 3.11 is required (drake 1.51.1 wheels); found $$py = $$ver"; exit 1; fi; \
	echo "[install] creating $(VENV) with $$py"; \
	[ -x $(PY) ] || $$py -m venv $(VENV)
	@echo "[install] pip install -e '.[dev]' (drake, numpy, open3d-cpu, matplotlib, pyyaml, pytest)"
	@$(PY) -m pip install -q --upgrade pip
	@$(PY) -m pip install -q -e '.[dev]'
	@$(PY) -c "import pydrake, open3d, numpy, matplotlib; print('[install] ok: drake', pydrake.__version__ if hasattr(pydrake, '__version__') else '', 'open3d', open3d.__version__, 'numpy', numpy.__version__)"
	@touch $(STAMP)

run: install
	@$(HRC) run $(MAIN_EXPERIMENT) --out $(RUN_DIR); code=$$?; \
	echo "[run] outputs of $(MAIN_EXPERIMENT) are in $(abspath $(RUN_DIR)) (summary.json, signals.npz, figures/)"; \
	exit $$code

# one pytest worker per core (pytest-xdist); a test file's tests stay on one worker (module fixtures run once);
# the 20 slowest tests are listed at the end
test: install
	@$(PY) -m pytest -q -n auto --dist loadfile --durations=20

# every experiment at full length, in parallel over the cores, then reports/reproduction/index.html (+ .md)
reproduce: install
	@$(HRC) reproduce --runs runs/reproduction --out reports/reproduction

bench: install
	@$(HRC) bench --out runs/bench/bench.json

models: install
	@$(PY) -m hrc_drake.modelgen

diagrams: install
	@$(PY) -m hrc_drake.diagrams

clean:
	rm -rf $(VENV) runs reports build *.egg-info .pytest_cache
