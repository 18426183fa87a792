# Two commands: `make demo` and `make test`. Each sets everything up from scratch.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY_SOURCES := python tests benchmarks

.PHONY: demo test setup build wheel lint rust-test py-test pytest bench clean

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

lint: build
	cargo fmt --all --check
	cargo clippy --all-targets -- -D warnings
	$(BIN)/ruff check $(PY_SOURCES)
	$(BIN)/ruff format --check $(PY_SOURCES)
	$(BIN)/mypy
	$(BIN)/python -m mypy.stubtest pistondyn._core

rust-test:
	cargo test --release --workspace

# tests/test_wheel.py installs the wheel of `wheel` into a fresh venv and runs it there.
py-test: build wheel
	$(MAKE) --no-print-directory pytest

# The Python suite alone, on what `build` and `wheel` made.
pytest:
	$(BIN)/python -m pytest

# Everything. The Rust tests (compiled, then run) go beside the Python suite: each keeps
# about one core busy, and on two cores this saves their time from the whole run. Each
# one's output is shown when it finishes.
test: lint wheel
	$(MAKE) --no-print-directory -j2 --output-sync=target rust-test pytest

bench: build
	cargo bench -p reynolds --bench film
	$(BIN)/python benchmarks/bench_film.py

clean:
	rm -rf $(VENV) target out dist
