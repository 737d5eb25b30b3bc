# Set-up is automatic: every target that needs the project creates .venv and installs it.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: all test run regenerate build bench clean

all: test

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[dev]"
	touch $(STAMP)

build: $(STAMP)
	$(PY) -m generated build

test: build
	$(PY) -m pytest -q

# The main job so far: the model summary, then the thesis experiments of chapters 3-6
# (figures in out/figures). `ilc reproduce` (report and results table) replaces this.
run: build
	$(VENV)/bin/ilc models
	for chapter in chapter3 chapter4 chapter5 chapter6; do \
		$(VENV)/bin/ilc experiment $$chapter --plot-dir out/figures || exit 1; \
	done

regenerate: $(STAMP)
	$(PY) -m symbolic regenerate

bench: build
	$(VENV)/bin/ilc bench

clean:
	-test -x $(PY) && $(PY) -m generated clean
	rm -rf build *.egg-info .pytest_cache
	find . -name __pycache__ -type d -prune -not -path "./$(VENV)/*" -exec rm -rf {} +
