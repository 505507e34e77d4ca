# sketchpose — `make help` lists the targets. The README's two set-up commands are
# `make demo` and `make test`; both install what they need first.

SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out
# Defined before the rules that name them (make expands prerequisites as it reads them).
WEBAPP := python/sketchpose/webapp/index.html
WEB_SRC := $(shell find web/src -type f) web/index.html web/package.json web/vite.config.ts web/tsconfig.json

.DEFAULT_GOAL := help
PHOTO ?= ../shared/data/photos/coco_000000000785_skier.jpg
.PHONY: help install install-photo demo demo-photo test test-rust test-python fuzz lint format types bench bench-batch bench-sequence clean eval-mocap serve web test-web test-e2e

help: ## List the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F ':.*## ' '{printf "  make %-12s %s\n", $$1, $$2}'

# The environment counts as made once its stamp exists, so a creation that was
# interrupted (a python without pip) is made again from scratch.
$(VENV)/.made:
	@scripts/bootstrap.sh
	rm -rf $(VENV)
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	touch $@

install: $(VENV)/.made $(WEBAPP) ## Create .venv, build the package into it with its dev tools (and the web app)
	$(PY) -m pip install --quiet 'maturin>=1.7,<2'
	$(VENV)/bin/maturin develop --release --quiet --extras dev

demo: install ## Pose the default actor to the bundled drawing; writes $(OUT)/demo
	$(VENV)/bin/sketchpose demo -o $(OUT)/demo

# The extra's requirements are read from pyproject.toml: `pip install .[photo]` would build
# the package again, and `sketchpose[photo]` would come from the registry.
install-photo: install ## Also install the optional photo extra (MediaPipe, about 440 MB) for detect and photo
	$(PY) -m pip install --quiet $$(sed -n 's/^photo = \[\(.*\)\].*/\1/p' pyproject.toml | tr -d '",')

demo-photo: install-photo ## Detect and pose the person in $(PHOTO) (the COCO skier); writes $(OUT)/demo-photo
	@if [ -f $(PHOTO) ]; then $(VENV)/bin/sketchpose photo $(PHOTO) -o $(OUT)/demo-photo; \
	else echo "demo-photo: skipped: $(PHOTO) is absent (the shared photos are not on this machine)"; fi

test: install test-rust test-python test-web test-e2e lint ## Run every test (Rust, Python, web, browser) and the linters

test-rust: ## Rust unit, property and integration tests
	cargo test --workspace --quiet

test-python: install ## Python tests (pytest, hypothesis)
	$(PY) -m pytest -q

# make test runs 60 cases a kind of the same suite; the counts are printed (-s).
FUZZ_EXAMPLES ?= 10000
fuzz: install ## Fuzz requests, export documents, BVH and GLB rigs: 10,000 mutated cases a kind (long), with the counts
	SKETCHPOSE_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(PY) -m pytest -q -s -p no:cacheprovider tests/python/test_fuzz.py

lint: install web/node_modules/.package-lock.json ## clippy, rustfmt, ruff, stubtest; no import circles (madge, Rust modules, import-linter); wire types fresh
	@t=$$(mktemp -d) && $(PY) scripts/wire_schema.py $$t/wire.schema.json && (cd web && node scripts/wire-types.mjs $$t/wire.schema.json $$t/wire.gen.ts) \
		&& cmp -s $$t/wire.schema.json web/src/wire.schema.json && cmp -s $$t/wire.gen.ts web/src/wire.gen.ts; ok=$$?; rm -rf $$t; \
		[ $$ok = 0 ] || { echo "lint: web/src/wire.schema.json or wire.gen.ts is stale (the pydantic models changed): run make types"; exit 1; }
	cd web && npx madge --circular --extensions ts --ts-config tsconfig.json src
	cargo clippy --workspace --all-targets --quiet -- -D warnings
	cargo fmt --all -- --check
	$(PY) scripts/rust_module_cycles.py crates/sketchpose-core/src
	$(VENV)/bin/ruff check python tests testdata
	$(VENV)/bin/ruff format --check python tests testdata
	$(PY) -m mypy.stubtest sketchpose._native
	$(VENV)/bin/lint-imports --no-cache

# The web app's wire types come from the pydantic request and response models.
types: install web/node_modules/.package-lock.json ## Regenerate web/src/wire.schema.json and wire.gen.ts from the pydantic models
	$(PY) scripts/wire_schema.py web/src/wire.schema.json
	cd web && npm run --silent types

format: ## Format Rust and Python
	cargo fmt --all
	$(VENV)/bin/ruff format python tests testdata
	$(VENV)/bin/ruff check --fix python tests testdata

bench: install ## Criterion benchmarks, the Python API and the HTTP server benchmarks (load run included)
	cargo bench -p sketchpose-core --bench posing
	$(PY) -m pytest -q tests/benchmarks --benchmark-enable

BATCH_ITEMS ?= 10000
bench-batch: install ## sketchpose batch throughput: 10,000 demo requests (BATCH_ITEMS) on 1 and 2 local workers; writes $(OUT)/bench-batch
	$(PY) scripts/bench_batch.py --items $(BATCH_ITEMS) --workers 1,2 -o $(OUT)/bench-batch

SEQUENCE_FRAMES ?= 10000
bench-sequence: install ## sketchpose video on 10,000 frames of given marks (SEQUENCE_FRAMES, a shared clip looped), 3 runs; writes $(OUT)/bench-sequence
	$(PY) scripts/bench_sequence.py --frames $(SEQUENCE_FRAMES) --runs 3 -o $(OUT)/bench-sequence

MOCAP ?= ../shared/data/bvh
eval-mocap: install ## Real-motion evaluation over $(MOCAP) (skipped when absent); writes $(OUT)/eval-mocap
	@if [ -d $(MOCAP) ]; then \
		$(VENV)/bin/sketchpose eval mocap $(MOCAP) --frames 30 --noise-px 0,2,5 \
			--marks torso+ends,torso+ends+via,all --actor own,default -o $(OUT)/eval-mocap; \
	else echo "eval-mocap: skipped: $(MOCAP) is absent (the shared motion-capture clips are not on this machine)"; fi

clean: ## Remove build outputs and the virtual environment
	cargo clean
	rm -rf $(VENV) $(OUT)
	rm -rf python/sketchpose/webapp web/node_modules

# The web app (web/, TypeScript + three.js) is built by vite into the Python package, which
# serves it; an installed package needs no npm.
web/node_modules/.package-lock.json: web/package-lock.json
	@scripts/bootstrap.sh web
	cd web && npm ci --no-audit --no-fund --loglevel=error

$(WEBAPP): web/node_modules/.package-lock.json $(WEB_SRC)
	cd web && npm run --silent build -- --logLevel warn

web: $(WEBAPP) ## Build the web app into python/sketchpose/webapp

serve: install ## Serve the web app and the API on http://127.0.0.1:8000/
	$(VENV)/bin/sketchpose serve

test-web: web/node_modules/.package-lock.json ## Web type check (tsc) and unit tests (vitest)
	cd web && npx tsc --noEmit && npx vitest run

test-e2e: install ## Browser tests: headless Debian chromium driven by playwright
	@scripts/bootstrap.sh e2e
	$(PY) -m pytest -q tests/e2e
