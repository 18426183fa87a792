# Two commands: `make demo` and `make test`. Each sets everything up from scratch.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY_SOURCES := python tests benchmarks

.PHONY: demo test ci setup build wheel lint lint-rust lint-py rust-test py-test pytest bench clean

$(BIN)/maturin:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "maturin>=1.9,<2"

# Release build of the extension into the venv, with the package's and the dev dependencies.
build: $(BIN)/maturin
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(BIN)):$$PATH \
		$(BIN)/maturin develop --release --extras dev --quiet

setup: build

# Release abi3 wheel and sdist into dist/, replacing the previous ones. The wheel is built
# from the checkout, so it shares the release artefacts in target/ with `build`
# (`maturin build --sdist` would compile everything again from the unpacked sdist).
# `--compatibility pypi` with `--auditwheel check`: the lowest manylinux tag the extension's
# glibc references allow, checked by maturin's auditwheel, or a failed build (never the
# plain `linux` tag that package indexes refuse).
wheel: $(BIN)/maturin
	rm -f dist/pistondyn-*.whl dist/pistondyn-*.tar.gz
	$(BIN)/maturin sdist --out dist
	$(BIN)/maturin build --release --interpreter $(BIN)/python --out dist --quiet \
		--compatibility pypi --auditwheel check

demo: build
	$(BIN)/pistondyn run --out out

lint: lint-rust lint-py

# Needs no venv or release build (clippy checks in target/debug): `make test` runs it beside
# `build`.
lint-rust:
	cargo fmt --all --check
	cargo clippy --all-targets -- -D warnings

lint-py: build
	$(BIN)/ruff check $(PY_SOURCES)
	$(BIN)/ruff format --check $(PY_SOURCES)
	$(BIN)/mypy
	$(BIN)/python -m mypy.stubtest pistondyn._core

rust-test:
	cargo test --release --workspace

# tests/test_wheel.py installs the wheel of `wheel` into a fresh venv and runs it there.
py-test: build wheel
	$(MAKE) --no-print-directory pytest

# The Python suite alone, on what `build` and `wheel` made, in two processes (two cores; a
# module's tests stay in one process, so its module-scoped fixtures are computed once).
pytest:
	$(BIN)/python -m pytest -n 2 --dist loadscope

# Everything, two steps at a time (two cores), each step's output shown when it finishes:
# clippy beside the release build (pip's install and the one-crate-at-a-time compile of
# faer leave a core free), then the Python suite and beside it the Rust tests and the
# Python lint.
test:
	$(MAKE) --no-print-directory -j2 --output-sync=target ci

ci: lint-rust build wheel pytest rust-test lint-py

# In `make test` only: the wheel and the Rust tests after the release build, whose compiled
# dependencies they reuse (same profile and features, see crates/pistondyn-py/Cargo.toml),
# so nothing compiles twice; the Python suite after the wheel (tests/test_wheel.py).
ifeq ($(MAKECMDGOALS),ci)
wheel rust-test: | build
pytest: | build wheel
endif

bench: build
	cargo bench -p reynolds --bench film
	$(BIN)/python benchmarks/bench_film.py

clean:
	rm -rf $(VENV) target out dist
