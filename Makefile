# Two commands: `make demo` and `make test`. Each sets everything up from scratch.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY_SOURCES := python tests benchmarks

.PHONY: demo test setup build lint rust-test py-test bench clean

$(BIN)/maturin:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "maturin>=1.9,<2"

# Release build of the extension into the venv, with the package's and the dev dependencies.
build: $(BIN)/maturin
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(BIN)):$$PATH \
		$(BIN)/maturin develop --release --extras dev --quiet

setup: build

demo: build
	$(BIN)/pistondyn run --out out

lint: build
	cargo fmt --all --check
	cargo clippy --all-targets -- -D warnings
	$(BIN)/ruff check $(PY_SOURCES)
	$(BIN)/ruff format --check $(PY_SOURCES)
	$(BIN)/mypy
	$(BIN)/python -m mypy.stubtest pistondyn._core

rust-test:
	cargo test --release --workspace

py-test: build
	$(BIN)/python -m pytest

test: lint rust-test py-test

bench: build
	cargo bench -p reynolds --bench film
	$(BIN)/python benchmarks/bench_film.py

clean:
	rm -rf $(VENV) target out
