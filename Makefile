# Build and test cochlea-wfe and its book.
#
#   make book    build the HTML book into book/_build/html (warnings are errors)
#   make test    build the book if it is not up to date, then run the test suite (tests/);
#                every chapter is executed once, by the build (see environment-notes.md)
#   make lint    ruff
#   make bench   run benchmarks/run.py, if present
#   make lab     open the chapters in JupyterLab (if installed)
#   make figures Figs. 1-7 and Table 1 into book/_build/figures (python -m cochlea figures)
#   make clean   remove the virtual environment, the built book and all caches
#
# `book` and `test` create .venv (python3 -m venv) when it is missing and install the
# pinned toolchain (requirements/book.txt) and the package (editable) into it; a stamp
# file makes that step a no-op until pyproject.toml or the requirements change.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
REQS   := requirements/book.txt
STAMP  := $(VENV)/.installed
PIP    := $(BIN)/python -m pip --disable-pip-version-check
# tests/book_build.py: the one book build (and its freshness stamp) of `book` and `test`.
BUILD_BOOK := $(BIN)/python tests/book_build.py
# --all: re-read and so re-execute every chapter on every build, so the book always matches
# the code and every page's warnings count. `make book BOOKFLAGS=` builds incrementally.
BOOKFLAGS ?= --all

# Many small dense matrices are solved: threaded BLAS only oversubscribes the cores
# (see environment-notes.md).
export OMP_NUM_THREADS      := 1
export OPENBLAS_NUM_THREADS := 1
export MKL_NUM_THREADS      := 1
# Use the .venv's python3 kernelspec, never a user-wide one of the same name.
export JUPYTER_PREFER_ENV_PATH := 1
# The tools of .venv first, for the kernels that the book and the tests start.
export PATH := $(CURDIR)/$(BIN):$(PATH)

.PHONY: book test lint bench lab clean venv figures

venv: $(STAMP)

$(STAMP): pyproject.toml $(REQS)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet -r $(REQS)
	$(PIP) install --quiet --no-build-isolation --no-deps -e .
	$(PIP) check
	@touch $@

book: $(STAMP)
	$(BUILD_BOOK) $(BOOKFLAGS)

# The book first (unless its last build is a successful build of the current sources), so
# that every chapter is executed once: the notebook and browser tests check that build.
test: $(STAMP)
	$(BUILD_BOOK) --if-stale --quiet
	$(BIN)/python -m pytest $(PYTESTFLAGS)

lint: $(STAMP)
	$(BIN)/ruff check .

bench: $(STAMP)
	@if [ -f benchmarks/run.py ]; then \
		$(BIN)/python benchmarks/run.py; \
	else \
		echo "benchmarks/run.py does not exist yet: nothing to run."; \
	fi

figures: $(STAMP)
	$(BIN)/python -m cochlea figures book/_build/figures --format png,pdf

lab: $(STAMP)
	@if $(BIN)/python -c "import jupyterlab" 2>/dev/null; then \
		$(BIN)/jupyter lab --ServerApp.root_dir=book; \
	else \
		echo "JupyterLab is not installed in $(VENV). To install it and open the chapters:"; \
		echo "    $(BIN)/pip install jupyterlab && make lab"; \
		echo "The chapters are MyST-markdown notebooks: jupytext (installed) lets"; \
		echo "JupyterLab open each book/*.md as a notebook (right-click > Open With > Notebook)."; \
	fi

clean:
	rm -rf $(VENV) book/_build .pytest_cache .ruff_cache .benchmarks *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
