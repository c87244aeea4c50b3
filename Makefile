# One runner for people and CI. `make demo` and `make test` work on a fresh clone with
# only the toolchains installed (Rust stable, Python 3.11, gcc, make).

CARGO ?= cargo
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
FUZZ_SECONDS ?= 300

.PHONY: demo view viewer wasm-tools test lint rust-test python-test python-package browser-test interchange-test c-test npm embed-test blender-test bench bench-python bench-embed fuzz toolchain clean

# The wasm-bindgen CLI must match the wasm-bindgen crate in Cargo.lock exactly.
WASM_BINDGEN_VERSION := $(shell sed -n '/^name = "wasm-bindgen"$$/{n;s/version = "\(.*\)"/\1/p;}' Cargo.lock)
WASM_OUT := target/wasm32-unknown-unknown/wasm/animcurve_wasm.wasm
CHROMIUM ?= /usr/bin/chromium

demo:
	$(CARGO) run --release -q -p animcurve-cli -- demo

test: viewer lint rust-test python-test browser-test interchange-test embed-test

# The browser build of the core (viewer/pkg), which `animcurve view` embeds. Installs the
# wasm32 target and the matching wasm-bindgen CLI when missing. (`cargo install` without
# --locked: the CLI's own lock file pins a crate that crates.io no longer serves.)
wasm-tools:
	@rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
	@wasm-bindgen --version 2>/dev/null | grep -qx "wasm-bindgen $(WASM_BINDGEN_VERSION)" || \
		$(CARGO) install -q wasm-bindgen-cli --version $(WASM_BINDGEN_VERSION)

viewer: wasm-tools
	$(CARGO) build -q -p animcurve-wasm --target wasm32-unknown-unknown --profile wasm
	wasm-bindgen --target web --no-typescript --out-dir viewer/pkg $(WASM_OUT)

# The viewer on the bundled walker rig (a copy under out/, so edits leave testdata alone).
view: viewer
	mkdir -p out/view
	cp testdata/walker.anim testdata/walker.skel out/view/
	$(CARGO) run --release -q -p animcurve-cli -- view out/view/walker.anim --skel out/view/walker.skel

# The viewer in headless Chromium (Debian's package) driven by playwright-core.
browser-test: viewer
	@test -x $(CHROMIUM) || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }
	cd viewer/tests && npm ci --no-audit --no-fund --loglevel=error
	$(CARGO) build -q -p animcurve-cli
	CHROMIUM=$(CHROMIUM) node --test --test-concurrency=1 viewer/tests/

# The C ABI (crates/animcurve-capi): the header compiles as C11 and C++, and the checks in
# tests/c run against the shared library and the static one.
CC ?= cc
CXX ?= c++
C_OUT := target/c
CAPI := crates/animcurve-capi
C_FLAGS := -std=c11 -Wall -Wextra -Werror -pedantic -O1 -I $(CAPI)/include
c-test:
	$(CARGO) build -q -p animcurve-capi
	mkdir -p $(C_OUT)
	@if command -v $(CXX) >/dev/null; then \
		echo '#include "animcurve.h"' | $(CXX) -x c++ -std=c++17 -Wall -Werror -fsyntax-only -I $(CAPI)/include - && echo "the header compiles as C++"; \
	else echo "SKIP: no C++ compiler ($(CXX)), so the header's C++ check did not run"; fi
	$(CC) $(C_FLAGS) $(CAPI)/tests/c/test_capi.c -L target/debug -lanimcurve_c -Wl,-rpath,$(CURDIR)/target/debug -lm -lpthread -o $(C_OUT)/test_capi
	$(CC) $(C_FLAGS) $(CAPI)/tests/c/test_capi.c target/debug/libanimcurve_c.a -lm -lpthread -ldl -o $(C_OUT)/test_capi_static
	$(C_OUT)/test_capi testdata
	$(C_OUT)/test_capi_static testdata

# The npm package (bindings/npm): the core built for wasm32 and bound twice, for Node
# (`require('animcurve')`, synchronous) and for browsers and bundlers (`animcurve/web`),
# packed into target/npm/animcurve-$(NPM_VERSION).tgz, which the test installs as a user would.
NPM_DIR := bindings/npm
NPM_VERSION := $(shell sed -n 's/^  "version": "\(.*\)",$$/\1/p' $(NPM_DIR)/package.json)
JS_WASM := target/wasm32-unknown-unknown/wasm/animcurve_js.wasm
npm: wasm-tools
	$(CARGO) build -q -p animcurve-js --target wasm32-unknown-unknown --profile wasm
	wasm-bindgen --target nodejs --weak-refs --out-dir $(NPM_DIR)/pkg/node $(JS_WASM)
	wasm-bindgen --target web --weak-refs --out-dir $(NPM_DIR)/pkg/web $(JS_WASM)
	mkdir -p target/npm
	cd $(NPM_DIR) && npm pack --silent --pack-destination ../../target/npm >/dev/null
	rm -rf target/npm/consumer && mkdir -p target/npm/consumer
	cd target/npm/consumer && echo '{"name":"consumer","private":true}' > package.json && \
		npm install --silent --no-audit --no-fund ../animcurve-$(NPM_VERSION).tgz

# The C library and the npm package against hand calculations, their refusals, and the
# command line's numbers on every bundled file (and ../shared/data when it is there); the
# package's TypeScript types against a consumer (tsc from npm).
embed-test: c-test npm
	$(CARGO) build -q -p animcurve-cli
	cd tests/embedding && npm ci --no-audit --no-fund --loglevel=error
	tests/embedding/node_modules/.bin/tsc -p tests/embedding/tsconfig.json
	node --test tests/embedding/

# Blender (bpy, a 1 GB install, so not part of `make test`): its F-curves of every handle
# type evaluated against animcurve's weighted keys, and its glTF and USD importers and glTF
# exporter against animcurve's files and reader, pose for pose (tests/blender).
BLENDER_VENV := .venv-blender
blender-test:
	@test -x $(BLENDER_VENV)/bin/python || $(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install -q --upgrade pip
	$(BLENDER_VENV)/bin/python -m pip install -q bpy pytest numpy ./bindings/python
	$(BLENDER_VENV)/bin/python -m pytest -q tests/blender

# The files animcurve writes, read by the tools that read them: the Khronos glTF
# validator and three.js (GLTFLoader + AnimationMixer) in node.
interchange-test:
	cd tests/interchange && npm ci --no-audit --no-fund --loglevel=error
	$(CARGO) build -q -p animcurve-cli
	node --test tests/interchange/

toolchain:
	@rustup component add rustfmt clippy >/dev/null 2>&1 || true

lint: toolchain
	$(CARGO) fmt --all --check
	$(CARGO) clippy --all-targets -- -D warnings
	$(CARGO) clippy -p animcurve-python -- -D warnings
	# The fuzz targets live outside the workspace: built here so a changed API cannot leave
	# them stale (`make fuzz` runs them; libFuzzer itself is left out, it is C++).
	cd fuzz && $(CARGO) fmt --check && $(CARGO) clippy -q --bins --no-default-features -- -D warnings

# The default members: plain `cargo test` needs no Python.
rust-test:
	$(CARGO) test

$(VENV)/.installed: requirements-test.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements-test.txt
	touch $@

# The Python package, built by maturin into the venv (what `pip install ./bindings/python` does).
python-package: $(VENV)/.installed
	$(PY) -m pip install -q ./bindings/python

python-test: python-package
	$(CARGO) build -q -p animcurve-cli
	$(PY) -m pytest -q tests/crosscheck
	$(PY) -m pytest -q bindings/python/tests
	$(PY) -m pytest -q tests/batch

bench-python: python-package
	$(PY) bench/python_bench.py

# The C ABI against the Rust calls it wraps (criterion), and the npm package from Node.
bench-embed: npm
	$(CARGO) bench -p animcurve-capi --bench abi
	node bench/npm_bench.mjs

# Criterion benchmarks; the table is what docs/benchmarks.md quotes.
bench:
	rm -rf target/criterion
	$(CARGO) bench -p animcurve --bench channel
	$(CARGO) bench -p animcurve --bench clip
	$(CARGO) bench -p animcurve --bench rotations
	$(CARGO) bench -p animcurve-io --bench decode
	$(CARGO) bench -p animcurve-io --bench interchange
	$(PYTHON) scripts/bench_table.py
	$(CARGO) build --release -q -p animcurve-cli
	$(PYTHON) scripts/quality_table.py

# Each fuzz target for FUZZ_SECONDS (default 300 s), or for FUZZ_RUNS inputs when that is
# set (the figure docs/benchmarks.md quotes: `make fuzz FUZZ_RUNS=10000000`). Corpora start
# from fuzz/seeds (small, committed) and the project's testdata.
FUZZ_TARGETS ?= anim_parse evaluate bvh_parse acz_read skel_parse expression_parse registry_load
FUZZ_LIMIT = $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS),-max_total_time=$(FUZZ_SECONDS))
fuzz:
	@command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	for t in $(FUZZ_TARGETS); do \
		mkdir -p fuzz/corpus/$$t fuzz/seeds/$$t && \
		(cd fuzz && $(CARGO) +nightly fuzz run --sanitizer none $$t corpus/$$t seeds/$$t ../testdata -- $(FUZZ_LIMIT) -rss_limit_mb=2048 -max_len=65536) || exit 1; \
	done

clean:
	$(CARGO) clean
	rm -rf $(VENV) out viewer/pkg viewer/tests/node_modules
