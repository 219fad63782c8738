# Set-up contract: `make demo` and `make test` each create .venv when missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
CONFIG ?= examples/sounding_rocket.toml

.PHONY: demo test lint bench docs clean

# uv (from PyPI, into the venv) installs in ~5 s what pip takes ~30 s for; where uv cannot
# be had or fails, pip does the same install.
install = ($(BIN)/python -m uv --version >/dev/null 2>&1 && \
	$(BIN)/python -m uv pip install --quiet --compile-bytecode --python $(BIN)/python $(1)) || \
	$(BIN)/python -m pip install --quiet $(1)

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check uv || \
		echo "uv not available: installing with pip"

$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(call install,-e .)
	touch $@

$(VENV)/.installed-test: $(BIN)/python pyproject.toml
	$(call install,-e ".[test]")
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/flexrocket demo $(CONFIG) --out out

test: $(VENV)/.installed-test
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest -q

bench: $(VENV)/.installed-test
	$(BIN)/python benchmarks/run_all.py

# The measured table of docs/validation.md, from the record `make test` leaves in out/.
docs: test
	$(BIN)/python docs/make_validation.py out/validation.json
	$(BIN)/python -m flexrocket.schema > docs/case-file.md

clean:
	rm -rf out .pytest_cache .ruff_cache
