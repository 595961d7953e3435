# Quick start: `make demo` runs the sandbox, `make test` runs the tests.
# Both create or refresh .venv from the pinned requirements by themselves.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
HEADLESS := SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy

.PHONY: demo test bench check clean-venv

$(STAMP): requirements.txt requirements-dev.txt
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt -r requirements-dev.txt
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) main.py

test: $(STAMP)
	$(HEADLESS) $(PY) -m pytest -q

bench: $(STAMP)
	$(HEADLESS) $(PY) main.py bench

check: $(STAMP)
	$(PY) main.py check scenarios/*.toml

clean-venv:
	rm -rf $(VENV)
