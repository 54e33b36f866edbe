# Two entry points for users: `make book` and `make test` (see README.md); `make quick` for
# the inner loop of development.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The venv is the lock's whole environment (requirements.lock, generated from the direct pins
# of requirements.txt by `make lock`), then graspnb itself, editable and without dependencies.
STAMP := $(VENV)/.installed-$(shell cat requirements.lock requirements.txt pyproject.toml | \
	cksum | cut -d' ' -f1)
# `make lock` resolves in a throwaway venv with this uv, never in .venv.
UV := uv==0.13.15
LOCK_VENV := _build/.lock-venv
# (pytest sets MPLBACKEND=Agg in tests/conftest.py; the notebooks pin the inline backend.)
# The kernels run by nbmake and the book build warn about debugger file validation otherwise.
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# One BLAS thread per process. These targets already run a process per core, and OpenBLAS's
# idle threads spin on the cores the others need: `make test` took 909 s of CPU so, against
# 1310 s with the idle threads put to sleep at once (OPENBLAS_THREAD_TIMEOUT=4), and chapter
# 9 28 s beside chapter 10, against 76 s with OpenBLAS's defaults (benchmarks/RESULTS.md).
# One thread is also one result on every machine: OpenBLAS's multi-threaded path (any count
# above one) rounds differently in the last bits, which simulated thresholds show in their
# noise digits. `make test OPENBLAS_NUM_THREADS=2` overrides it.
export OPENBLAS_NUM_THREADS := 1
# Everything a chapter's outputs depend on besides the chapter itself (its code cells, which
# jupyter-cache matches one chapter at a time): the package, the examples, the book's
# extensions, the lock. A new state of any of it (a file's name or its bytes) is a new, empty
# cache, shared by `make test` and `make book`, so no page can show an earlier state of the code.
STATE_FILES := $(sort $(wildcard graspnb/*.py graspnb/*/*.py graspnb/*/*.html \
	graspnb/*/*.mplstyle graspnb/*/data/*.json examples/*.toml _ext/*.py)) requirements.lock
STATE := $(shell { echo $(STATE_FILES); cat $(STATE_FILES); } | cksum | cut -d' ' -f1)
CACHE := _build/.jupyter_cache/$(STATE)
# nbmake skips anything under a folder named _build, so the executed copies live here.
EXECUTED := .chapters
TEST_BOOK := _build/test
# The configuration of a book built from the cache: _config.yml's `force` turned to `cache`.
CACHED_CONFIG = sed -e 's|execute_notebooks: force|execute_notebooks: cache\n  cache: $(CURDIR)/$(CACHE)|' \
	-e 's|: _ext$$|: $(CURDIR)/_ext|' _config.yml > $(1)
WORKERS ?= 2

.PHONY: book book-fresh test quick lint unit notebooks test-book book-checks \
	chapters-chain untouched bench clean lock

$(STAMP):
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	rm -f $(VENV)/.installed-* && touch $@

# Regenerate requirements.lock from requirements.txt after changing a pin (README,
# "Installing"): every package of the environment pinned, for any Python 3.11 on Linux.
lock:
	rm -rf $(LOCK_VENV) && $(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install --quiet --disable-pip-version-check $(UV)
	awk '/^#/ {print; next} {exit}' requirements.lock > $(LOCK_VENV)/header
	$(LOCK_VENV)/bin/uv pip compile requirements.txt --python-version 3.11 \
		--python-platform linux --no-header --annotation-style line \
		--no-emit-package graspnb --quiet -o $(LOCK_VENV)/body
	{ cat $(LOCK_VENV)/header; grep -v '^#' $(LOCK_VENV)/body | grep -v '^$$'; } \
		> requirements.lock
	rm -rf $(LOCK_VENV)

# The reader's book, in _build/html, built from the cache of this STATE: the chapters it
# lacks (all of them after a change of the code, only those whose code cells changed
# otherwise) are executed first, side by side, on copies in .chapters/book. Sphinx then
# starts without its saved environment (--all) and renders every page from the cache.
book: $(STAMP)
	$(BIN)/python tools/cache_chapters.py execute --workers $(WORKERS) book $(CACHE) \
		$(EXECUTED)/book
	rm -rf _build/html _build/.doctrees _build/jupyter_execute _build/book-config.yml
	$(BIN)/python tools/cache_chapters.py check book $(CACHE)
	$(call CACHED_CONFIG,_build/book-config.yml)
	$(BIN)/jupyter-book build . --config _build/book-config.yml --all -W -n --keep-going
	@$(MAKE) --no-print-directory untouched

# The same from nothing: no cache, every chapter executed.
book-fresh: clean
	@$(MAKE) --no-print-directory book

lint: $(STAMP)
	$(BIN)/ruff check graspnb tests book benchmarks _ext tools
	$(BIN)/lint-imports

# The inner loop: lint, import contracts, unit tests without the slow ones.
quick: lint
	$(BIN)/python -m pytest -n $(WORKERS) -m "not book and not slow" -p no:cacheprovider

# Unit tests. `make test` leaves out those that read the chapters nbmake executed (marked
# chapters) and runs them after nbmake, in book-checks; alone they execute their own copy.
UNIT := not book
unit: $(STAMP)
	$(BIN)/python -m pytest -n $(WORKERS) -m "$(UNIT)" -p no:cacheprovider

# nbmake tests every chapter, on copies in .chapters/test (never in book/), and stores them
# in the cache of this STATE, which the test book is built from: each chapter runs once per
# `make test`, and a `make book` after it executes nothing.
notebooks: $(STAMP)
	$(BIN)/python tools/cache_chapters.py execute --all --workers $(WORKERS) book $(CACHE) \
		$(EXECUTED)/test

# The test book, from the chapters nbmake ran (built in _build/test: a reader's _build/html
# stays as it is). Strict: any warning fails.
test-book: $(STAMP)
	rm -rf $(TEST_BOOK) && mkdir -p $(TEST_BOOK)
	$(BIN)/python tools/cache_chapters.py check book $(CACHE)
	$(call CACHED_CONFIG,$(TEST_BOOK)/config.yml)
	$(BIN)/jupyter-book build . --config $(TEST_BOOK)/config.yml --path-output $(TEST_BOOK) \
		--all -W -n --keep-going

# The checks of the test book's HTML (one Chromium, pages side by side), and the tests that
# read the chapters nbmake executed.
book-checks: $(STAMP)
	GRASPNB_BOOK_HTML=$(CURDIR)/$(TEST_BOOK)/_build/html \
		GRASPNB_EXECUTED_CHAPTERS=$(CURDIR)/$(EXECUTED)/test/book \
		$(BIN)/python -m pytest -m "book or chapters" -p no:cacheprovider
	@$(MAKE) --no-print-directory untouched

untouched:
	@untracked="$$(git ls-files --others --exclude-standard book)"; \
	if [ -n "$$untracked" ]; then echo "running the notebooks wrote into book/: $$untracked"; exit 1; fi

# Everything, on both cores at once: the unit tests beside the chapters' chain (nbmake, the
# strict test book, its checks). Each part's output is printed when it ends.
test: lint
	@$(MAKE) --no-print-directory -j 2 --output-sync=target unit chapters-chain \
		UNIT="not book and not chapters"

# In this order, one at a time (`make -k test` goes on past a failure, as make would).
chapters-chain: $(STAMP)
	@$(MAKE) --no-print-directory -j 1 notebooks test-book book-checks

bench: $(STAMP)
	$(BIN)/python benchmarks/static_analysis.py

# Everything the builds and the tools leave behind (the venv stays).
clean:
	rm -rf _build .chapters .pytest_cache .ruff_cache .jupyter_cache .import_linter_cache
