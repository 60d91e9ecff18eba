# The two commands of a fresh machine: `make demo` (the main job) and `make test`.
CARGO ?= cargo
BIN := target/release/schlick-rtl

.PHONY: demo test tools build bench lint

tools:
	@bash scripts/install-tools.sh

build:
	$(CARGO) build --release

demo: tools build
	@bash scripts/demo.sh

test: tools
	$(CARGO) build --release
	$(CARGO) test --release

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --all-targets -- -D warnings

bench:
	$(CARGO) bench
