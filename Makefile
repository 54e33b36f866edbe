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
# Everything a chapter's outputs depend on: a new state of any of it is a new, empty cache.
STATE := $(shell cat $(sort $(wildcard graspnb/*.py graspnb/*/*.py graspnb/*/*.html \
	graspnb/*/*.mplstyle examples/*.toml book/*.ipynb _ext/*.py)) requirements.lock | \
	cksum | cut -d' ' -f1)
# nbmake skips anything under a folder named _build, so the executed copies live here.
EXECUTED := .chapters
CACHE := _build/.jupyter_cache/$(STATE)
TEST_BOOK := _build/test
WORKERS ?= 2

.PHONY: book test quick lint unit notebooks test-book book-checks bench clean lock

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

# The reader's book, in _build/html. `make clean` first, so that Sphinx starts without its
# saved environment: every chapter is executed against the current graspnb.
book: $(STAMP) clean
	$(BIN)/jupyter-book build . --all -W -n --keep-going

lint: $(STAMP)
	$(BIN)/ruff check graspnb tests book benchmarks _ext tools
	$(BIN)/lint-imports

# The inner loop (about a minute): lint, import contracts, unit tests without the slow ones.
quick: lint
	$(BIN)/python -m pytest -n $(WORKERS) -m "not book and not slow" -p no:cacheprovider

unit: $(STAMP)
	$(BIN)/python -m pytest -n $(WORKERS) -m "not book" -p no:cacheprovider

# nbmake tests every chapter, on copies in .chapters (never in book/), and keeps
# their outputs for the test book: each chapter runs once per `make test`.
notebooks: $(STAMP)
	rm -rf $(EXECUTED) && mkdir -p $(EXECUTED)
	cp -r book examples $(EXECUTED)/
	$(BIN)/python -m pytest --nbmake --overwrite -n $(WORKERS) -p no:cacheprovider \
		$(EXECUTED)/book
	$(BIN)/python tools/cache_chapters.py book $(EXECUTED)/book $(CACHE)

# The test book, from the chapters nbmake ran (built in _build/test: a reader's _build/html
# stays as it is). Strict: any warning fails.
test-book: $(STAMP)
	rm -rf $(TEST_BOOK) && mkdir -p $(TEST_BOOK)
	sed -e 's|execute_notebooks: force|execute_notebooks: cache\n  cache: $(CURDIR)/$(CACHE)|' \
		-e 's|: _ext$$|: $(CURDIR)/_ext|' _config.yml > $(TEST_BOOK)/config.yml
	$(BIN)/jupyter-book build . --config $(TEST_BOOK)/config.yml --path-output $(TEST_BOOK) \
		--all -W -n --keep-going

book-checks: $(STAMP)
	GRASPNB_BOOK_HTML=$(CURDIR)/$(TEST_BOOK)/_build/html $(BIN)/python -m pytest -m book \
		-p no:cacheprovider
	@untracked="$$(git ls-files --others --exclude-standard book)"; \
	if [ -n "$$untracked" ]; then echo "running the notebooks wrote into book/: $$untracked"; exit 1; fi

test: lint unit notebooks test-book book-checks

bench: $(STAMP)
	$(BIN)/python benchmarks/static_analysis.py

# Everything the builds and the tools leave behind (the venv stays).
clean:
	rm -rf _build .chapters .pytest_cache .ruff_cache .jupyter_cache .import_linter_cache
