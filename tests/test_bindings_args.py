"""The bindings' scalar arguments: a wrong type names the argument; a slow case's velocity
Newton ends at the round-off of its forces instead of failing on a tolerance."""

from __future__ import annotations

import ast
import math
import warnings
from pathlib import Path

import pytest

import pistondyn as pd
from pistondyn import _core

FILM = {
    "radius": 1e-2,
    "clearance": 1e-5,
    "viscosity": 1e-2,
    "piston_length": 2e-2,
    "band_end": 2e-2,
    "pin_z": 1e-2,
    "e_top": 0.0,
    "e_bottom": 0.0,
    "de_top": 0.0,
    "de_bottom": 0.0,
    "sliding_speed": 1.0,
    "p_top": 1e5,
    "p_bottom": 1e5,
}


@pytest.mark.parametrize("name", ["radius", "p_bottom", "sliding_speed"])
def test_a_wrong_type_names_the_argument(name: str) -> None:
    with pytest.raises(TypeError, match=f"argument '{name}': must be real number"):
        _core.FilmSolver().solve(**{**FILM, name: "a"})


def test_a_wrong_count_type_names_the_argument() -> None:
    with pytest.raises(TypeError, match="argument 'n_theta'"):
        _core.FilmSolver(n_theta="a")  # type: ignore[arg-type]


def test_a_very_slow_case_runs_past_the_velocity_newton() -> None:
    # At 0.01 Hz the net film loads are tiny against the absolute pressures' terms: the
    # residual reaches its round-off (7.8e-16 N) above the old relative test and Newton
    # used to fail at 179 deg of the first cycle.
    case = pd.Case().replace({"operating.speed": 0.01, "numerics.max_cycles": 2})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = pd.simulate(case)
    assert result.cycles == 2


def test_jfo_with_sor_is_refused_at_construction() -> None:
    with pytest.raises(pd.CaseError, match="solver = 'sor': is not offered for 'jfo'") as info:
        _core.FilmSolver(cavitation="jfo", solver="sor")
    assert info.value.field == "solver" and info.value.value == "sor"
    # The band LU always runs: 'direct' would be ignored, so it is refused too, and what
    # is reported is what runs.
    with pytest.raises(pd.CaseError, match="solver = 'direct': is not offered for 'jfo'"):
        _core.FilmSolver(cavitation="jfo", solver="direct")
    assert _core.FilmSolver(cavitation="jfo").solver == "banded"


def test_the_classes_document_themselves() -> None:
    assert _core.FilmSolver.__doc__ and "cavitation" in _core.FilmSolver.__doc__
    assert _core.Stepper.__doc__ and "caps" not in _core.Stepper.__doc__
    # FilmSolver's runtime docstring is the stub's (the words; the lines break otherwise).
    stub = ast.parse((Path(_core.__file__).parent / "_core.pyi").read_text(encoding="utf-8"))
    (cls,) = [c for c in stub.body if isinstance(c, ast.ClassDef) and c.name == "FilmSolver"]
    assert (ast.get_docstring(cls) or "").split() == _core.FilmSolver.__doc__.split()


@pytest.mark.parametrize("f", [1.0, 0.5, 0.0])
def test_a_starved_skirt_end_feeds_the_film_in_proportion_to_its_fill(f: float) -> None:
    # FILM is a parallel gap with equal end pressures sliding at U > 0: nothing builds a
    # pressure, and the fill f fed at the skirt end crosses the band as the Couette flux:
    # -pi R U C f through every face in the piston's frame, plus U times the gap's area
    # 2 pi R C relative to the bore: pi R U C (2 - f).
    sol = _core.FilmSolver(24, 8, "jfo").solve(**FILM, skirt_fraction=f)
    r, u, c = FILM["radius"], FILM["sliding_speed"], FILM["clearance"]
    exact = math.pi * r * u * c * (2.0 - f)
    # Round-off of the sums over the ring's 24 columns: 1e-13 of the flooded flow.
    assert sol.flow_bottom == pytest.approx(exact, rel=0, abs=1e-13 * math.pi * r * u * c)
    assert sol.flow_top == pytest.approx(exact, rel=0, abs=1e-13 * math.pi * r * u * c)


@pytest.mark.parametrize("name", ["crown_fraction", "skirt_fraction"])
def test_a_starved_end_needs_the_mass_conserving_film(name: str) -> None:
    with pytest.raises(pd.CaseError, match=f"{name}.*needs the mass-conserving film") as info:
        _core.FilmSolver(24, 8, "gumbel").solve(**FILM, **{name: 0.5})
    assert info.value.field == name
    with pytest.raises(pd.CaseError, match=r"must lie in \[0, 1\]"):
        _core.FilmSolver(24, 8, "jfo").solve(**FILM, **{name: 1.5})


def test_a_cavity_pressure_the_gas_line_would_ignore_is_refused() -> None:
    with pytest.raises(pd.CaseError, match=r"cavity_pressure.*cavitation_threshold") as info:
        _core.FilmSolver(24, 8, "gumbel").solve(**FILM, cavity_pressure=0.9e5)
    assert info.value.field == "cavity_pressure"
