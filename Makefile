# Two commands for a new user (see README): `make run` and `make test`.
# Both create .venv with the project and its test extra on first use.
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin

.PHONY: run test test-slow lint bench paper clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

run: $(BIN)/.installed
	$(BIN)/hipstudy run

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q

test-slow: $(BIN)/.installed
	$(BIN)/python -m pytest -q -m slow

lint: $(BIN)/.installed
	$(BIN)/ruff check .

bench: $(BIN)/.installed
	$(BIN)/python benchmarks/kernel.py
	$(BIN)/python benchmarks/campaign.py

# The paper's four experiments and the friction map, then their reports (reports/paper/).
PAPER_STUDIES = implant_size initial_position friction clearance friction_map
paper: $(BIN)/.installed
	for study in $(PAPER_STUDIES); do $(BIN)/hipstudy run --study $$study || exit 1; done
	for study in $(PAPER_STUDIES); do \
	    $(BIN)/hipstudy report results/$$study.zarr --out reports/paper/$$study || exit 1; done
	$(BIN)/python reports/paper/findings.py > reports/paper/findings_numbers.md

clean:
	rm -rf $(VENV) results
