"""Hostile inputs: out-of-range values, extreme combinations and wrong types are each a
:class:`~pistondyn.PistondynError` (a :class:`~pistondyn.CaseError` for bad input), never a
raw Python exception, an overflow, a NaN or a numpy warning."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pistondyn
from pistondyn import Case, CaseError, PistondynError, PistondynWarning, simulate
from pistondyn.case import SECTIONS, Rule
from pistondyn.errors import (
    ContactError,
    ConvergenceError,
    NumericalError,
    ResultFileError,
    StepRangeError,
)
from pistondyn.settle import settle

PACKAGE = Path(pistondyn.__file__).resolve().parent

TINY = {
    "numerics.n_theta": 8,
    "numerics.n_z": 4,
    "numerics.steps_per_cycle": 36,
    "numerics.max_cycles": 2,
}
"""The smallest grid and cycle the rules allow: a case runs in milliseconds."""


def numeric_fields() -> list[tuple[str, Rule]]:
    """Every number-valued case field (floats, integers, optional numbers) and its rule."""
    out = []
    for section, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            number = f.metadata["number"] or (
                isinstance(f.default, int | float) and not isinstance(f.default, bool)
            )
            if number:
                out.append((f"{section}.{f.name}", f.metadata["check"]))
    return out


NUMERIC = numeric_fields()
KEYS = [k for k, _ in NUMERIC]
BOUNDS = {k: r.bounds for k, r in NUMERIC}


def test_every_numeric_field_has_a_finite_range_shown_in_the_case_file() -> None:
    assert len(NUMERIC) >= 40  # the sections' numeric fields, none missed by the filter
    lines = Case().to_toml().splitlines()
    for key, rule in NUMERIC:
        assert isinstance(rule, Rule) and rule.bounds is not None, key
        lo, hi = rule.bounds
        assert math.isfinite(lo) and math.isfinite(hi) and lo < hi, key
        # The comment line above the field (or above its "(unset)" line) states the range.
        section, name = key.split(".")
        body = lines[lines.index(f"[{section}]") :]
        k = next(i for i, t in enumerate(body) if t.startswith((f"{name} = ", f"# {name} = ")))
        assert rule.text in body[k - 1], key
        assert rule.text.startswith(("in [", "in (", "an integer in")), key


# The inputs (issue 16, §1): each outside any physical range.
@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("operating.speed", 1e300),
        ("piston.mass", 1e308),
        ("operating.discharge_pressure", 1e300),
        ("piston.clearance", 1e-300),
        ("oil.viscosity", 1e300),
        ("operating.speed", 10**400),  # an int beyond the float range
        ("piston.pin_z", 5e-324),  # subnormal
    ],
)
def test_values_outside_any_physical_range_are_case_errors(key: str, value: object) -> None:
    with pytest.raises(CaseError) as info:
        Case().replace({key: value})
    assert info.value.field == key and info.value.value == value
    lo, hi = BOUNDS[key]
    assert "must be" in info.value.rule
    if isinstance(value, float) and abs(value) >= sys.float_info.min:  # a range violation
        assert f"{lo:g}, {hi:g}" in info.value.rule


EXTREME_FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-30, 1e30, 1e300, 1.7e308, -1e300]),
)
EXTREMES = st.one_of(
    EXTREME_FLOATS,
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from(["1e-3", None, True, [1.0], {"a": 1}]),
)


@given(key=st.sampled_from(KEYS), value=EXTREMES)
@settings(max_examples=600, deadline=None)
def test_any_value_is_a_case_error_or_a_case_inside_the_range(key: str, value: Any) -> None:
    try:
        case = Case().replace({key: value})
    except CaseError as err:
        # One message naming a dotted field (this one or the one a cross-field rule
        # names), the value and the rule.
        assert err.field in KEYS or err.field.split("[")[0] in KEYS, err.field
        assert str(err).startswith(f"{err.field} = ")
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if number and abs(value) < 1e308 and math.isfinite(value) and err.field == key:
            lo, hi = BOUNDS[key]
            if not lo <= float(value) <= hi:
                assert f"{lo:g}, {hi:g}" in err.rule or f"{lo}, {hi}" in err.rule
        return
    got = case.get(key)
    if got is None:
        assert value is None
        return
    lo, hi = BOUNDS[key]
    assert isinstance(got, int | float) and lo <= got <= hi


CORNERS = {k: b for k, b in BOUNDS.items() if k not in TINY}


@st.composite
def corner_changes(draw: st.DrawFn) -> dict[str, float]:
    """1-4 fields at once, each at an end of its range (or just inside it)."""
    keys = draw(st.lists(st.sampled_from(sorted(CORNERS)), min_size=1, max_size=4, unique=True))
    out: dict[str, float] = {}
    for k in keys:
        lo, hi = CORNERS[k]
        v = draw(
            st.sampled_from([lo, hi, float(np.nextafter(lo, hi)), float(np.nextafter(hi, lo))])
        )
        out[k] = int(v) if k.startswith("numerics.") and isinstance(Case().get(k), int) else v
    return out


NON_FINITE_WORD = re.compile(r"\b(nan|inf)\b", re.IGNORECASE)


@given(changes=corner_changes())
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_cases_at_the_ends_of_the_ranges_run_without_overflow(changes: dict[str, float]) -> None:
    """What the rules accept, the kernel runs: a result with finite figures, or a physical
    failure (wall contact, a failed iteration) with finite numbers in its message — never a
    raw exception, a NaN, an overflow or a numpy warning (warnings are errors here;
    pistondyn's own, not settled or doubtful, are allowed)."""
    try:
        case = Case().replace({**TINY, **changes})
    except CaseError:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", PistondynWarning)
        try:
            r = simulate(case)
        except (ContactError, ConvergenceError, NumericalError) as err:
            assert not NON_FINITE_WORD.search(str(err)), str(err)
            return
    s = r.summary
    for name in ("friction_power", "oil_leakage", "min_film", "max_eccentricity_ratio"):
        assert math.isfinite(getattr(s, name)), (name, changes)
    assert np.all(np.isfinite(r.e_top)) and np.all(np.isfinite(r.force))


# -- the Python API's wrong types (issue 16, §2) ------------------------------------------


def test_simulate_of_a_path_or_a_dict_says_what_it_needs() -> None:
    for bad in ("x.toml", {"oil": {"viscosity": 1e-3}}):
        with pytest.raises(CaseError, match=r"must be a pistondyn\.Case") as info:
            simulate(bad)  # type: ignore[arg-type]
        assert info.value.field == "case"


def test_replace_needs_a_mapping_of_dotted_names() -> None:
    with pytest.raises(CaseError, match="must be a mapping") as info:
        Case().replace([("oil.viscosity", 1e-3)])  # type: ignore[arg-type]
    assert info.value.field == "changes"
    with pytest.raises(CaseError, match="must be a dotted string") as info:
        Case().replace({5: 1e-3})  # type: ignore[dict-item]
    assert info.value.field == "5"


def test_from_toml_needs_a_path() -> None:
    with pytest.raises(CaseError, match="must be the case file's path") as info:
        Case.from_toml(123)  # type: ignore[arg-type]
    assert info.value.field == "path" and info.value.value == 123


def test_settled_states_needs_an_integer_grid() -> None:
    for bad in ("a", 0, 2.5, True):
        with pytest.raises(CaseError, match="must be an integer >= 1") as info:
            pistondyn.settled_states(Case().replace(TINY), grid=bad)  # type: ignore[arg-type]
        assert info.value.field == "grid"


@pytest.mark.parametrize(
    ("vary", "field", "rule"),
    [
        ("f", "vary", "must map dotted fields"),
        ({"f": (1,)}, "f", "must be a numeric case field"),
        ({"piston.clearance": (1,)}, "piston.clearance", r"a \(low, high\) pair"),
        ({"piston.clearance": "2e-6:6e-6"}, "piston.clearance", r"a \(low, high\) pair"),
        ({5: (1, 2)}, "5", "must be a numeric case field"),
    ],
)
def test_optimize_names_a_bad_box(vary: Any, field: str, rule: str) -> None:
    with pytest.raises(CaseError, match=rule) as info:
        pistondyn.optimize(Case().replace(TINY), vary, trials=1)
    assert info.value.field == field


def test_optimize_takes_one_or_two_objectives() -> None:
    three = ("friction_power", "oil_leakage", "max:min_film")
    box = {"piston.clearance": (np.float64(3e-6), np.float64(5e-6))}  # numpy bounds pass
    with pytest.raises(CaseError, match=r"one objective .* or two"):
        pistondyn.optimize(Case().replace(TINY), box, objectives=three)
    with pytest.raises(CaseError, match=r"one objective .* or two") as info:
        pistondyn.optimize(
            Case().replace(TINY), {"piston.clearance": (3e-6, 5e-6)}, objectives=three
        )
    assert info.value.field == "objective"


def test_film_solver_with_a_text_radius_is_a_type_error_that_says_what_it_needs() -> None:
    # The bindings' own conversion: a TypeError naming the expected type.
    solver = pistondyn.FilmSolver(n_theta=24, n_z=8)
    with pytest.raises(TypeError, match="real number"):
        solver.solve(
            radius="a",  # type: ignore[arg-type]
            clearance=4e-6,
            viscosity=5e-3,
            piston_length=22e-3,
            band_end=20.8e-3,
            pin_z=11e-3,
            e_top=0.0,
            e_bottom=0.0,
            de_top=0.0,
            de_bottom=0.0,
            sliding_speed=1.0,
            p_top=6e5,
            p_bottom=1e5,
        )


# -- no plain ValueError/IndexError from settle, simulate, result (issue 16, §2) ----------


@pytest.mark.parametrize(
    "module",
    [
        "settle.py",
        "simulate.py",
        "result.py",
        "cycle_map.py",
        "outcome.py",
        "replay.py",
        "verdict.py",
        "multistability.py",
        "parallel.py",
        "refrigerant.py",
        "dilution.py",
        "thermal.py",
        "envelope.py",
    ],
)
def test_every_raise_in_the_module_is_a_pistondyn_error(module: str) -> None:
    """Static: each ``raise Name(...)`` names a PistondynError subclass (or re-raises)."""
    tree = ast.parse((PACKAGE / module).read_text(encoding="utf-8"))
    local = {
        n.name: n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)
    }  # module-private error classes
    for node in ast.walk(tree):
        if not isinstance(node, ast.Raise) or node.exc is None:
            continue
        exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
        if not isinstance(exc, ast.Name):
            continue  # re-raising an error object (err, out.with_traceback(...))
        name = exc.id
        if name in local or name[0].islower():
            continue  # a private control-flow signal or a variable holding an error
        if name == "ImportError":
            continue  # at import: an extension built from other sources (not an input)
        cls = getattr(pistondyn.errors, name, None)
        assert isinstance(cls, type) and issubclass(cls, PistondynError), (module, name)


def test_settle_refuses_bad_controls_with_case_errors() -> None:
    def never(state: Any) -> Any:
        raise AssertionError("not called")

    start = (0.0, 0.0, 0.0, 0.0)
    for kwargs, field in (
        ({"max_cycles": 0}, "max_cycles"),
        ({"max_cycles": "9"}, "max_cycles"),
        ({"scale": -1.0}, "scale"),
        ({"scale": "a"}, "scale"),
        ({"tol": 0.0}, "tol"),
        ({"wall": math.inf}, "wall"),
        ({"near_wall": 1.5}, "near_wall"),
        ({"method": "fast"}, "method"),
    ):
        args: dict[str, Any] = {"scale": 1.0, **kwargs}
        with pytest.raises(CaseError) as info:
            settle(never, start, **args)
        assert info.value.field == field


@pytest.fixture(scope="module")
def tiny_result() -> pistondyn.Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistondynWarning)
        return simulate(Case().replace(TINY))


def test_film_at_outside_the_cycle_is_a_step_range_error(tiny_result: pistondyn.Result) -> None:
    for k in (-1, 36, 10**9):
        with pytest.raises(StepRangeError, match=r"0\.\.35") as info:
            tiny_result.film_at(k)
        assert isinstance(info.value, IndexError) and isinstance(info.value, CaseError)
    with pytest.raises(CaseError, match="an integer"):
        tiny_result.film_at(2.5)  # type: ignore[arg-type]
    old = dataclasses.replace(tiny_result, start_state=None)
    with pytest.raises(ResultFileError, match="no start_state"):
        old.film_at(3)


def test_a_file_that_is_not_a_result_is_a_result_file_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ResultFileError, match="not a pistondyn result") as info:
        pistondyn.Result.load(bad)
    assert isinstance(info.value, ValueError)
