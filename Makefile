# Two commands: `make demo` and `make test`. Both build .venv when it is missing or stale,
# from the lock only: requirements/dev.txt, every package pinned with its hashes (see
# `make lock`), so two machines a year apart install the same bytes.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LOCK := requirements/dev.txt
# What `make test-latest` builds: the newest releases that pyproject.toml's ranges allow.
LATEST := .venv-latest
EXTRAS := test,bench,ray,viewer,docs
# The lock's exports: what make installs (dev) and the optional 5 GB extra (baselines).
EXPORT := $(BIN)/uv export --quiet --frozen --no-emit-project
DEV_SETS := --extra test --extra bench --extra ray --extra viewer --extra docs --group build --group lock

# What test-latest prints first: each package whose newest release is not the locked one.
define NEWER
import re, sys
from importlib import metadata
name = lambda text: re.sub(r"[-_.]+", "-", text).lower()
pins = {}
for line in open(sys.argv[1], encoding="utf-8"):
    if re.match(r"[A-Za-z0-9]", line):
        package, version = line.split()[0].split("==")
        pins.setdefault(name(package), []).append(version)
newer = []
for dist in sorted(metadata.distributions(), key=lambda d: name(d.metadata["Name"])):
    package, version = name(dist.metadata["Name"]), dist.version
    if package != "attentional" and version not in pins.get(package, []):
        newer.append(f"  {package} {version} (the lock has {', '.join(pins.get(package, ['none']))})")
print("releases that differ from the lock:", *(newer or ["  none"]), sep="\n")
endef
export NEWER

.PHONY: demo test lint bench docs lock test-latest baselines clean

# A venv made anew from the lock: pip, setuptools and wheel first (the editable install is
# built with them, not with whatever the registry serves that day), then everything else.
$(STAMP): $(LOCK) pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes --only-binary :all: -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/attentional experiment fig3 --out runs/demo

# The checks of a venv's bin folder $(1): lint, types, the whole test suite.
checks = $(1)/ruff check src tests benchmarks && $(1)/mypy && $(1)/python -m pytest -n 2

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy

test: $(STAMP)
	$(call checks,$(BIN))

bench: $(STAMP)
	@for f in benchmarks/*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

# The documentation site (mkdocs.yml): docs/ with the README as its home page, into site/.
# --strict: a broken link, a missing page or a page outside the navigation fails the build.
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --site-dir site

# The lock made again from pyproject.toml's ranges, every package at its newest release
# there; then its exports. Review the diff of uv.lock and run `make test` before committing.
lock: $(STAMP)
	$(BIN)/uv lock --upgrade
	$(EXPORT) $(DEV_SETS) -o $(LOCK)
	$(EXPORT) --all-extras --group build -o requirements/baselines.txt

# The optional PPO baseline (stable-baselines3 and torch, about 5 GB), from the same lock.
baselines: $(STAMP)
	$(BIN)/python -m pip install --quiet --require-hashes --only-binary :all: \
		-r requirements/baselines.txt

# The whole suite on the newest releases the ranges allow, in a throwaway venv beside
# .venv: what the next `make lock` would bring. Not part of CI: it depends on the day.
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip setuptools wheel
	$(LATEST)/bin/python -m pip install --quiet --upgrade -e ".[$(EXTRAS)]"
	@$(LATEST)/bin/python -c "$$NEWER" $(LOCK)
	$(call checks,$(LATEST)/bin)

clean:
	rm -rf $(VENV) $(LATEST) build site *.egg-info src/*.egg-info .pytest_cache .mypy_cache \
		.ruff_cache
