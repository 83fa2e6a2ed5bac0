# gearpipe in two commands on a fresh machine: `make run` (the studies) and `make test`.
# Both create the virtual environment .venv if it is missing and install gearpipe with the
# locked dependency versions of requirements/lock.txt; a second call installs nothing until the
# lock or pyproject.toml change. `make help` lists the targets.

# Python that creates .venv: PYTHON=... or, by default, the first of these on PATH that is new
# enough. Snakemake 9 needs Python 3.11.
PYTHON_CANDIDATES := python3 python3.14 python3.13 python3.12 python3.11
PYTHON_OK := import sys; sys.exit(sys.version_info < (3, 11))
VENV := .venv
VPY := $(VENV)/bin/python
LOCK := requirements/lock.txt
PIP := $(VPY) -m pip --disable-pip-version-check
# Extra arguments for snakemake (run, report) or pytest (test), e.g. ARGS="--cores 4".
ARGS :=
# The linter and formatter, installed into $(VENV) by `make lint` (not a dependency of gearpipe);
# one minor version, so that everyone formats alike.
RUFF := ruff>=0.17,<0.18
# The installed environment is stamped with a checksum of the lock and pyproject.toml.
STAMP := $(VENV)/.installed-$(shell cat $(LOCK) pyproject.toml 2>/dev/null | cksum 2>/dev/null | cut -d' ' -f1)

.PHONY: help setup run test report lint lock clean

help:
	@echo "make run      set up $(VENV) from $(LOCK) if needed, then snakemake --cores 2 \$$ARGS (results/)"
	@echo "make test     the same set-up, then the test suite (pytest \$$ARGS)"
	@echo "make report   run the workflow if needed, then the HTML report results/report.html"
	@echo "make lint     ruff format --check and ruff check (the settings of pyproject.toml)"
	@echo "make lock     regenerate $(LOCK) from pyproject.toml (UPGRADE=1: newest allowed versions)"
	@echo "make clean    remove results/, .snakemake/ and $(VENV)"
	@echo "Options: PYTHON=python3.12 (Python >= 3.11 that creates $(VENV)), ARGS=\"...\""

$(VPY):
	@py="$(PYTHON)"; \
	if [ -z "$$py" ]; then \
	  for p in $(PYTHON_CANDIDATES); do \
	    if command -v "$$p" >/dev/null 2>&1 && "$$p" -c '$(PYTHON_OK)' 2>/dev/null; then py=$$p; break; fi; \
	  done; \
	  if [ -z "$$py" ]; then \
	    echo "error: no Python >= 3.11 on PATH (tried $(PYTHON_CANDIDATES)): install one, or name it: make PYTHON=/path/to/python3.11" >&2; \
	    exit 1; \
	  fi; \
	elif ! "$$py" -c '$(PYTHON_OK)' 2>/dev/null; then \
	  echo "error: PYTHON=$$py is not Python >= 3.11 ($$("$$py" --version 2>&1 || echo 'not a working Python')); gearpipe needs 3.11 or newer" >&2; \
	  exit 1; \
	fi; \
	echo "==> creating $(VENV) with $$py ($$("$$py" --version 2>&1))"; \
	"$$py" -m venv "$(VENV)"

$(STAMP): | $(VPY)
	@$(VPY) -c '$(PYTHON_OK)' || { echo "error: $(VENV) has $$($(VPY) --version 2>&1), gearpipe needs Python >= 3.11: make clean, then make PYTHON=python3.11 ..." >&2; exit 1; }
	@echo "==> installing the locked dependencies ($(LOCK)) into $(VENV)"
	$(PIP) install --quiet -r $(LOCK)
	@echo "==> installing gearpipe (editable) into $(VENV)"
	$(PIP) install --quiet --no-deps -e .
	@rm -f $(VENV)/.installed-*
	@touch $@

setup: $(STAMP)
	@echo "==> $(VENV) is ready: gearpipe and the versions of $(LOCK)"

run: setup
	$(VENV)/bin/snakemake --cores 2 $(ARGS)

test: setup
	$(VPY) -m pytest $(ARGS)

report: setup
	$(VENV)/bin/snakemake --cores 2 $(ARGS)
	$(VENV)/bin/snakemake --report results/report.html $(ARGS)
	@echo "==> report: results/report.html"

lint: | $(VPY)
	@$(VENV)/bin/ruff --version >/dev/null 2>&1 || { echo "==> installing $(RUFF) into $(VENV)"; $(PIP) install --quiet "$(RUFF)"; }
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/ruff check .

lock: | $(VPY)
	@echo "==> installing uv (the lock tool) into $(VENV)"
	$(PIP) install --quiet "uv>=0.5"
	$(VENV)/bin/uv pip compile pyproject.toml --extra test --universal --python-version 3.11 --fork-strategy fewest \
	  --custom-compile-command "make lock" $(if $(UPGRADE),--upgrade) --output-file $(LOCK)
	@echo "==> $(LOCK) written: run make test, then commit it"

clean:
	rm -rf results .snakemake $(VENV)
