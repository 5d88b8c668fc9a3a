# Learning to Balance: set-up, book, tests and the student edition.
# Every target sets up .venv from requirements.txt first, so a fresh clone needs nothing by hand.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
READY  := $(VENV)/.ready
BOOK   := $(VENV)/bin/jupyter-book build . --toc book/_toc.yml --config book/_config.yml

.PHONY: setup book test unit nbval strict-book student student-check lab models benchmarks clean

$(READY): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(READY)

setup: $(READY)

## The static site, every notebook executed; a failing cell fails the build. Lands in _build/html.
book: setup
	$(BOOK) --all -W --keep-going

## Unit tests, nbval over every notebook, a strict book build, the student-edition check.
test: setup
	$(MAKE) --no-print-directory unit
	$(MAKE) --no-print-directory nbval
	$(MAKE) --no-print-directory strict-book
	$(MAKE) --no-print-directory student-check

unit: setup
	$(VENV)/bin/ruff check sbrlib tests benchmarks notebooks
	$(PY) -m pytest tests --ignore=tests/test_student_edition.py

nbval: setup
	$(PY) -m pytest --nbval-lax notebooks

strict-book: setup
	$(BOOK) --all -W --keep-going

## The student edition: solution cells become stubs, model answers are removed.
student: setup
	$(PY) -m sbrlib.student_edition notebooks _build/student

student-check: student
	$(PY) -m pytest tests/test_student_edition.py

lab: setup
	$(VENV)/bin/jupyter lab notebooks

## Retrain the shipped models in sbrlib/models/ (seeded) and check each reaches its promised figure.
models: setup
	$(PY) -m sbrlib.shipped

## Print the measured figures (throughput, GIF cost, training time and success rates).
benchmarks: setup
	for script in benchmarks/*.py; do echo "== $$script"; $(PY) $$script || exit 1; done

clean:
	rm -rf _build
