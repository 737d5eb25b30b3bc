# Set-up is automatic: every target that needs the project creates .venv and installs it.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: all test run regenerate build bench lint clean

all: test

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[dev]"
	touch $(STAMP)

build: $(STAMP)
	$(PY) -m generated build

test: build
	$(PY) -m pytest -q -n auto --dist worksteal

# The main job: every thesis experiment of chapters 3-6, figures and a report in out/.
run: build
	$(VENV)/bin/ilc reproduce --out out

regenerate: $(STAMP)
	$(PY) -m symbolic regenerate

bench: build
	$(VENV)/bin/ilc bench

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

clean:
	if [ -x $(PY) ]; then $(PY) -m generated clean; fi
	rm -rf build *.egg-info .pytest_cache
	find . -name __pycache__ -type d -prune -not -path "./$(VENV)/*" -exec rm -rf {} +
