"""The shipped case files: the baseline is exactly ``Case()``, the others differ from it
only in what they are for."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from pistondyn import Case, Result, simulate
from pistondyn.case import SECTIONS
from pistondyn.paper import table2

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
Array = npt.NDArray[np.float64]


def changes(case: Case) -> dict[str, object]:
    """The dotted fields where ``case`` differs from ``Case()``."""
    out = {}
    for name in SECTIONS:
        ours, default = getattr(case, name), getattr(Case(), name)
        for f in dataclasses.fields(ours):
            if getattr(ours, f.name) != getattr(default, f.name):
                out[f"{name}.{f.name}"] = getattr(ours, f.name)
    return out


def test_baseline_file_is_exactly_the_default_case() -> None:
    path = EXAMPLES / "baseline.toml"
    assert Case.from_toml(path) == Case()
    assert path.read_text(encoding="utf-8") == Case().to_toml()


def test_table2_files_are_the_papers_cases() -> None:
    for row in table2():
        name = f"table2_mu{row.viscosity * 1e3:g}_c{row.clearance * 1e6:g}.toml"
        case = Case.from_toml(EXAMPLES / name)
        assert case == Case().replace(row.changes()), name
        assert set(changes(case)) <= {"oil.viscosity", "piston.clearance"}, name


EXPECTED = {
    "baseline_pin_9.2mm.toml": {"piston.pin_z": 9.2e-3},
    "coarse.toml": {"numerics.n_theta": 24, "numerics.n_z": 8},
    "baseline_jfo.toml": {"numerics.cavitation": "jfo"},
    "baseline_barrel_2um.toml": {"skirt.barrel_height": 2e-6},
    "baseline_bore_taper.toml": {"bore.taper_crankcase": 1e-6},
    "baseline_bore_film.toml": {
        "numerics.cavitation": "jfo",
        "numerics.max_cycles": 1000,
        "oil.supply": "bore_film",
        "skirt.crown_relief_depth": 1e-6,
        "skirt.crown_relief_length": 3e-3,
    },
    "baseline_jfo_relief.toml": {
        "numerics.cavitation": "jfo",
        "skirt.crown_relief_depth": 1e-6,
        "skirt.crown_relief_length": 3e-3,
    },
    "baseline_oil_60c.toml": {
        "oil.temperature": 60.0,
        "oil.viscosity_40c": 32.0,
        "oil.viscosity_100c": 5.4,
        "oil.density": 860.0,
    },
    "baseline_lbp.toml": {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"},
    "baseline_thermal.toml": {
        "thermal.piston_material": "cast_iron",
        "thermal.bore_material": "cast_iron",
        "thermal.piston_temperature": 85.0,
        "thermal.bore_temperature": 75.0,
    },
    "baseline_lbp_diluted.toml": {
        "oil.temperature": 60.0,
        "oil.dilution": "flory_huggins",
        "oil.flory_huggins_r": 10.41,
        "oil.flory_huggins_w0": 938.0,
        "oil.flory_huggins_w1": -176.0,
        "oil.molar_mass": 0.69705,
        "operating.refrigerant": "R134a",
        "operating.rating_point": "ashrae_lbp",
    },
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_other_files_change_only_what_they_are_for(name: str) -> None:
    assert changes(Case.from_toml(EXAMPLES / name)) == EXPECTED[name]


def test_every_file_is_written_as_the_case_writes_it() -> None:
    files = sorted(EXAMPLES.glob("*.toml"))
    assert len(files) == 23
    for path in files:
        assert path.read_text(encoding="utf-8") == Case.from_toml(path).to_toml(), path.name
        assert 'solver = "auto"' in path.read_text(encoding="utf-8"), path.name


COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def _settles(case: Case) -> Result:
    r = simulate(case.replace(COARSE))
    assert r.status == "ok" and r.stable
    return r


def test_the_pressure_table_example_runs_its_table() -> None:
    # A measured-style cylinder pressure: 36 (crank angle, pressure) pairs over [0, 2π)
    # (the ideal cycle sampled every 10°, 4 digits); between them the cycle interpolates
    # linearly and periodically.
    case = Case.from_toml(EXAMPLES / "baseline_pressure_table.toml")
    assert set(changes(case)) == {"operating.pressure_table"}
    table = np.array(case.operating.pressure_table)
    assert table.shape == (36, 2) and table[0, 0] == 0.0 and table[-1, 0] < 2 * math.pi
    r = _settles(case)
    angle = np.mod(r.crank_angle, 2 * math.pi)
    expected = np.interp(angle, table[:, 0], table[:, 1], period=2 * math.pi)
    # Achieved: exactly equal (0.0); tolerance 1e-12 relative.
    assert r.cylinder_pressure == pytest.approx(expected, rel=1e-12)


def test_the_walther_example_takes_its_viscosity_from_the_temperature() -> None:
    # ASTM D341 through (40 °C, 32 mm²/s) and (100 °C, 5.4 mm²/s), evaluated here:
    # log10 log10(ν + 0.7) = A − B log10 T, μ = ρ ν.
    case = Case.from_toml(EXAMPLES / "baseline_oil_60c.toml")

    def w(nu: float) -> float:
        return math.log10(math.log10(nu + 0.7))

    t40, t100, t = (math.log10(x + 273.15) for x in (40.0, 100.0, 60.0))
    b = (w(32.0) - w(5.4)) / (t100 - t40)
    a = w(32.0) + b * t40
    nu = 10 ** (10 ** (a - b * t)) - 0.7
    assert case.viscosity == pytest.approx(860.0 * nu * 1e-6, rel=1e-12)
    assert 10e-3 < case.viscosity < 15e-3  # a VG 32 oil at 60 °C: about 13 mPa·s
    _settles(case)


def test_the_profile_table_example_is_its_measured_profile() -> None:
    case = Case.from_toml(EXAMPLES / "baseline_profile_table.toml")
    assert set(changes(case)) == {"skirt.profile_table"}
    table = np.array(case.skirt.profile_table)
    assert table[0, 0] == 0.0 and table[-1, 0] == case.piston.length
    assert np.asarray(case.deviation(table[:, 0])) == pytest.approx(table[:, 1], abs=1e-15)
    z = 0.5 * (table[2, 0] + table[3, 0])  # linear in between
    assert float(case.deviation(z)) == pytest.approx(0.5 * (table[2, 1] + table[3, 1]))
    r = _settles(case)
    # The minimum film from the profile, computed here: h = C + δ(z) − |e(z)| on the thrust
    # axis (no ovality), e linear along the piston; the candidates are the stations inside
    # the wetted band and the band's end (docs/theory.md, "Loads").
    c, length = case.piston.clearance, case.piston.length
    films = []
    for k in range(r.steps):
        z = np.r_[table[table[:, 0] <= r.band_end[k], 0], r.band_end[k]]
        e = r.e_top[k] + (r.e_bottom[k] - r.e_top[k]) * z / length
        films.append(float(np.min(c + np.interp(z, table[:, 0], table[:, 1]) - np.abs(e))))
    # Achieved: exactly equal (0.0); tolerance 1e-9 relative.
    assert r.min_film == pytest.approx(np.array(films), rel=1e-9)


def _thrust_axis_minimum(r: Result, gap: Callable[[int, Array], Array], stations: Array) -> Array:
    """The minimum film of each step from the gap on the thrust axis written out here,
    ``gap(k, z) − |e(z)|``, at the given stations inside the band and the band's end."""
    length = r.case.piston.length
    films = []
    for k in range(r.steps):
        z = np.r_[stations[stations <= r.band_end[k]], r.band_end[k]]
        e = r.e_top[k] + (r.e_bottom[k] - r.e_top[k]) * z / length
        films.append(float(np.min(gap(k, z) - np.abs(e))))
    return np.array(films)


def test_the_bore_taper_example_reads_the_bore_where_the_piston_is() -> None:
    # δ_b(ζ) = 1 µm ζ / bore.length, ζ from the bore's head end; the film at z below the
    # crown reads it at ζ = s + z, s the crown's displacement from TDC.
    case = Case.from_toml(EXAMPLES / "baseline_bore_taper.toml")
    bore = case.bore.length
    assert case.bore_profile() == [(0.0, 0.0), (bore, 1e-6)]
    r = _settles(case)
    c = case.piston.clearance

    def gap(k: int, z: Array) -> Array:
        return c + 1e-6 * (r.displacement[k] + z) / bore

    # Linear in z between the band's ends (the taper and the axis both): the ends suffice.
    films = _thrust_axis_minimum(r, gap, np.array([0.0]))
    # Achieved 1e-15 relative; tolerance 1e-9.
    assert r.min_film == pytest.approx(films, rel=1e-9)


def test_the_relieved_jfo_example_settles_near_the_centre() -> None:
    # The crown relief: δ(z) = 1 µm (1 − z/3 mm) above z = 3 mm. With it the mass-conserving
    # film settles off the wall on every grid (docs/validation.md); at 24×8 e/C ≈ 0.2.
    case = Case.from_toml(EXAMPLES / "baseline_jfo_relief.toml")
    # The verdict check off: its next coarser grid, 16×5, leaves the 3 mm relief about half
    # an axial cell, where the leakage is 33 % from 24×8's (3.250 against 4.879 cm³/h: first
    # order in the axial spacing); the grid study in docs/validation.md is the evidence.
    r = simulate(case.replace({**COARSE, "numerics.verdict_check": "off"}))
    assert r.status == "ok" and r.stable
    assert r.summary.max_eccentricity_ratio < 0.3
    c = case.piston.clearance

    def gap(k: int, z: Array) -> Array:
        return c + 1e-6 * np.clip(1.0 - z / 3e-3, 0.0, None)

    films = _thrust_axis_minimum(r, gap, np.array([0.0, 3e-3]))
    assert r.min_film == pytest.approx(films, rel=1e-9)
