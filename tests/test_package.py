"""The package's structure: one table of units, one error tree, no import circle, nothing
read from outside the repository, comments that cite documents in it."""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

import pytest

import pistondyn
from pistondyn import errors, units
from pistondyn.result import Summary

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "pistondyn"
SOURCES = [
    *PACKAGE.glob("*.py"),
    *(ROOT / "tests").glob("*.py"),
    *(ROOT / "benchmarks").glob("*.py"),
]


def test_every_error_and_warning_is_exported_from_one_tree() -> None:
    for name in errors.__all__:
        assert getattr(pistondyn, name) is getattr(errors, name), name
    assert issubclass(pistondyn.CaseError, pistondyn.PistondynError)
    assert issubclass(pistondyn.CaseError, ValueError)
    for name in ("ContactError", "ConvergenceError", "NumericalError"):
        assert issubclass(getattr(pistondyn, name), pistondyn.PistondynError)
    for name in ("NotSettledWarning", "PlausibilityWarning"):
        assert issubclass(getattr(pistondyn, name), pistondyn.PistondynWarning)
    from pistondyn import case, simulate, sweep

    assert case.CaseError is errors.CaseError
    assert importlib_module("pistondyn.sweep").RecordWarning.__mro__[1] is errors.PistondynWarning
    # Moved to errors.py, still importable where they were.
    assert importlib_module("pistondyn.sweep").RecordWarning is errors.RecordWarning
    assert importlib_module("pistondyn.sweep").WorkerStartError is errors.WorkerStartError
    assert importlib_module("pistondyn.cli").UsageError is errors.UsageError
    # Every class the package raises or issues is under one root.
    for name in errors.__all__:
        cls = getattr(errors, name)
        assert issubclass(cls, (errors.PistondynError, errors.PistondynWarning)), name
    shown = {n for n, v in vars(errors).items() if isinstance(v, type) and not n.startswith("_")}
    assert shown == set(errors.__all__)
    assert simulate is pistondyn.simulate and sweep is pistondyn.sweep


def importlib_module(name: str) -> object:
    import importlib

    return importlib.import_module(name)


def test_the_kernel_raises_the_packages_errors() -> None:
    with pytest.raises(pistondyn.CaseError) as info:
        pistondyn.FilmSolver(7, 8)
    assert info.value.field == "n_theta"


def pistondyn_imports(path: Path) -> set[str]:
    """The pistondyn modules a source file imports (``from pistondyn import x`` is x)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module == "pistondyn":
            found |= {f"pistondyn.{a.name}" for a in node.names}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pistondyn."):
            found.add(str(node.module))
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("pistondyn")}
    return found


def test_case_and_kinematics_import_no_circle() -> None:
    # The case knows its own stroke (Crank.stroke); kinematics builds on the case. The case
    # reads only modules below it (the oil's and refrigerant's properties, the dilution),
    # none of which reads the case.
    below = {
        "pistondyn._core",
        "pistondyn.errors",
        "pistondyn.oil",
        "pistondyn.refrigerant",
        "pistondyn.dilution",
    }
    assert pistondyn_imports(PACKAGE / "case.py") <= below
    for name in below - {"pistondyn._core", "pistondyn.errors"}:
        module = PACKAGE / f"{name.removeprefix('pistondyn.')}.py"
        assert "pistondyn.case" not in pistondyn_imports(module), name
    assert pistondyn_imports(PACKAGE / "oil.py") == {"pistondyn.errors"}
    assert "pistondyn.case" in pistondyn_imports(PACKAGE / "kinematics.py")


def test_the_package_imports_no_circle() -> None:
    # Every import counts, at the top, inside functions and for type checking only.
    graph = {
        f"pistondyn.{p.stem}": pistondyn_imports(p)
        for p in PACKAGE.glob("*.py")
        if p.stem != "__init__"
    }

    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), list(graph.get(start, ()))
        while todo:
            m = todo.pop()
            if m == goal:
                return True
            if m not in seen:
                seen.add(m)
                todo += graph.get(m, ())
        return False

    assert [m for m in graph if reaches(m, m)] == []
    # The result replays a step's film without the engine that made it.
    assert "pistondyn.simulate" not in graph["pistondyn.result"]
    assert "pistondyn.outcome" not in graph["pistondyn.replay"]


def test_settle_knows_nothing_of_pistons() -> None:
    assert pistondyn_imports(PACKAGE / "settle.py") == {"pistondyn.errors"}


@pytest.mark.parametrize(
    "path", [p for p in SOURCES if p.name != "test_package.py"], ids=lambda p: p.name
)
def test_sources_read_nothing_outside_the_repository(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    # The folder beside the checkout, spelt in pieces so that this file does not name it.
    folder = "sha" + "red"
    assert f"../{folder}" not in text and f"{folder}/data" not in text
    assert f'"{folder}"' not in text


@pytest.mark.parametrize(
    "path", [p for p in SOURCES if p.name != "test_package.py"], ids=lambda p: p.name
)
def test_comments_cite_documents_in_the_repository(path: Path) -> None:
    assert "DESIGN" not in path.read_text(encoding="utf-8")


def test_the_leakage_factor_is_written_once() -> None:
    hits = [p.name for p in PACKAGE.glob("*.py") if "3.6e9" in p.read_text(encoding="utf-8")]
    hits += [p.name for p in PACKAGE.glob("*.py") if "3600" in p.read_text(encoding="utf-8")]
    assert hits == ["units.py"]


def test_summary_table_covers_every_figure() -> None:
    import dataclasses

    numeric = [
        f.name
        for f in dataclasses.fields(Summary)
        if f.name not in ("cycles", "multistable", "plausibility", "contact_ranges", "grid_check")
    ]
    assert [q.name for q in units.SUMMARY] == numeric
    assert units.OIL_LEAKAGE.display(1e-6 / 3600) == pytest.approx(1.0)  # 1 cm³/h
    assert units.MIN_FILM.format(2.19e-6) == "2.190 µm"
    assert units.MIN_FILM_ANGLE.format(math.pi) == "180.0°"
    assert len(set(units.summary_keys())) == len(units.summary_keys())


@pytest.mark.parametrize(
    ("unit", "values", "factor", "shown"),
    [
        ("m", [2e-6, 5e-6], 1e6, "µm"),
        ("m", [9.2e-3, 13e-3], 1e3, "mm"),
        ("m", [1.5], 1.0, "m"),
        ("Pa·s", [4e-3, 15e-3], 1e3, "mPa·s"),
        ("Pa", [114.8e3], 1e-3, "kPa"),
        ("Pa", [1.4698e6], 1e-6, "MPa"),
        ("Hz", [60.0], 1.0, "Hz"),
        ("kg·m²", [3.93e-6], 1.0, "kg·m²"),
        ("-", [0.03], 1.0, "-"),
        ("m", [0.0], 1.0, "m"),
    ],
)
def test_engineering_scale(unit: str, values: list[float], factor: float, shown: str) -> None:
    f, u = units.engineering(unit, values)
    assert (f, u) == (pytest.approx(factor), shown)


def test_json_safe_writes_null_for_nan() -> None:
    data = {"a": [math.nan, 1.0, (math.inf, -math.inf)], "b": {"c": math.nan}, "d": "x"}
    text = json.dumps(units.json_safe(data), allow_nan=False)
    assert json.loads(text) == {"a": [None, 1.0, [None, None]], "b": {"c": None}, "d": "x"}


def test_the_kernels_record_is_exactly_the_declared_kernel_series() -> None:
    # One table (pistondyn.series): a series the kernel adds, drops or renames fails here.
    from pistondyn import _core, series
    from pistondyn.cycle_map import CaseMap

    assert sorted(series.KERNEL) == sorted(_core.STEP_OUTPUTS)
    assert len(set(series.KERNEL)) == len(series.KERNEL)
    cycle = CaseMap(pistondyn.Case().replace({"numerics.n_theta": 8, "numerics.n_z": 4}))(
        (0.0, 0.0, 0.0, 0.0)
    )
    assert sorted(cycle.series) == sorted(series.KERNEL)


def test_the_result_its_columns_and_files_derive_from_the_series_table() -> None:
    import dataclasses

    from pistondyn import result, series

    arrays = [f.name for f in dataclasses.fields(pistondyn.Result) if f.type == "Array"]
    assert arrays == [s.name for s in series.KEPT]
    assert tuple((s.name, s.column) for s in series.KEPT) == result.COLUMNS
    assert len({c for _, c in result.COLUMNS}) == len(result.COLUMNS)
    assert set(series.LATER) <= set(arrays)
    table = series.markdown()
    for s in series.KEPT:
        assert f"`{s.column}`" in table
