# Quick start: `make demo` runs the sandbox, `make test` runs the tests.
# Both create or refresh .venv from the pinned requirements by themselves.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
HEADLESS := SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy

.PHONY: demo test bench check kernel ray clean-venv

$(STAMP): requirements.txt requirements-dev.txt pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt -r requirements-dev.txt
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e .
	@touch $(STAMP)

# the fast path's C kernel (sandbox/core/kernel.py): built, or rebuilt when its source changed;
# without it everything still runs, on the slower numpy path
kernel: $(STAMP)
	@$(PY) -m sandbox.core.build_kernel || echo "warning: C kernel not built; the numpy path runs (slower)"

demo: kernel
	$(PY) main.py

test: kernel
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(HEADLESS) $(PY) -m pytest -q

bench: kernel
	$(PY) -m pip install --disable-pip-version-check -q -r requirements-bench.txt
	$(HEADLESS) $(PY) main.py bench
	$(HEADLESS) $(PY) main.py train --bench

check: $(STAMP)
	$(PY) main.py check scenarios/*.toml

# the optional Ray engine of `main.py drill --engine ray`
ray: $(STAMP)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements-ray.txt

clean-venv:
	rm -rf $(VENV)
