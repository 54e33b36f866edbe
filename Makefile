# Two entry points for users: `make book` and `make test` (see README.md).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat requirements.txt pyproject.toml | cksum | cut -d' ' -f1)
# (pytest sets MPLBACKEND=Agg in tests/conftest.py; the notebooks pin the inline backend.)
# The kernels run by nbmake and the book build warn about debugger file validation otherwise.
export PYDEVD_DISABLE_FILE_VALIDATION := 1

.PHONY: book test lint unit notebooks book-checks bench clean

$(STAMP):
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	rm -f $(VENV)/.installed-* && touch $@

# `make clean` first, so that Sphinx starts without its saved environment (--all would
# re-read every page too): every chapter is executed against the current graspnb.
book: $(STAMP) clean
	$(BIN)/jupyter-book build . --all -W -n --keep-going

lint: $(STAMP)
	$(BIN)/ruff check graspnb tests book benchmarks _ext

unit: $(STAMP)
	$(BIN)/python -m pytest -m "not book"

notebooks: $(STAMP)
	$(BIN)/python -m pytest --nbmake -p no:cacheprovider book

book-checks: $(STAMP)
	$(BIN)/python -m pytest -m book
	@untracked="$$(git ls-files --others --exclude-standard book)"; \
	if [ -n "$$untracked" ]; then echo "running the notebooks wrote into book/: $$untracked"; exit 1; fi

test: lint unit notebooks book book-checks

bench: $(STAMP)
	$(BIN)/python benchmarks/static_analysis.py

# Everything the builds and the tools leave behind (the venv stays).
clean:
	rm -rf _build .pytest_cache .ruff_cache .jupyter_cache
