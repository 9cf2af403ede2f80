# bristlebot explorer. Each target installs what is missing first (scripts/setup.sh).
PORT ?= 8000

.PHONY: serve build test bench bench-web bench-domain bench-optimize clean

## Build the explorer and serve it on http://127.0.0.1:$(PORT)
serve: build
	@echo "serving www/ on http://127.0.0.1:$(PORT) (Ctrl-C to stop)"
	python3 -m http.server $(PORT) --bind 127.0.0.1 --directory www

## Build www/ into a self-contained static site (copy the folder to any web host)
build:
	bash scripts/setup.sh build
	bash scripts/build-web.sh
	cargo build --release --bin bristlebot

## Run every test: fmt, clippy -D warnings, native tests, wasm build, browser tests
test:
	bash scripts/check.sh

## Native benchmarks (criterion): orbits, sweeps, closed forms, chart redraw
bench:
	cargo bench -p bristlebot-bench --bench solver

## Browser benchmark (headless Chromium): prints one JSON line of timings and sizes
bench-web:
	bash scripts/setup.sh test
	bash scripts/build-web.sh
	node tests/bench/web.mjs

## Browser benchmark of the whole chart for a seeded sample of bots across the domain
bench-domain:
	bash scripts/setup.sh test
	bash scripts/build-web.sh
	node tests/bench/domain_page.mjs

## The speed optimiser in the page and natively: prints one JSON document
bench-optimize:
	bash scripts/setup.sh test
	bash scripts/build-web.sh
	node tests/bench/optimize_page.mjs

clean:
	cargo clean
	rm -rf www/pkg tests/e2e/artifacts
