"""The bore's own profile (issue 19, item 4, and the bore's thermal taper of item 3): from
the case to the kernel, a uniform bore deviation against a clearance change, the film on a
tapered bore against an independent 1-D slider solved in the bore's frame, the sign of the
bore's wedge against the skirt's, the oil the crown sweeps over a tapered bore, the thermal
taper's closed form and bad inputs."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from conftest import film_inputs
from pistondyn import Case, CaseError, FilmSolver, simulate
from pistondyn.cycle_map import CaseMap

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
L = Case().piston.length
LB = Case().bore.length
R = Case().piston.radius
IRON = {"thermal.piston_material": "cast_iron", "thermal.bore_material": "cast_iron"}


# -- the case -------------------------------------------------------------------------------


def test_a_straight_bore_passes_no_profile_and_gives_todays_result_bit_for_bit() -> None:
    base = Case().replace(COARSE)
    assert base.bore_profile() is None and base.bore_lowest == 0.0
    zero_table = base.replace({"bore.profile_table": ((0.0, 0.0), (LB, 0.0))})
    assert zero_table.bore_profile() is None
    ref, r = simulate(base), simulate(zero_table)
    for name in ("e_top", "e_bottom", "force", "friction_force", "leakage", "min_film"):
        assert np.array_equal(getattr(r, name), getattr(ref, name)), name


def test_the_taper_and_a_table_reach_the_kernel_as_tables() -> None:
    taper = Case().replace({"bore.taper_head": -0.2e-6, "bore.taper_crankcase": 0.8e-6})
    assert taper.bore_profile() == [(0.0, -0.2e-6), (LB, 0.8e-6)]
    assert taper.bore_lowest == -0.2e-6
    table = ((0.0, 0.0), (0.01, 0.3e-6), (LB, -0.1e-6))
    measured = Case().replace({"bore.profile_table": table})
    assert measured.bore_profile() == [(z, d) for z, d in table]


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        (
            {"bore.profile_table": ((0.0, 0.0), (LB, 1e-6)), "bore.taper_head": 1e-7},
            "bore.taper_head",
            "replaces",
        ),
        (
            {"bore.profile_table": ((0.0, 0.0), (LB, 1e-6)), "bore.taper_crankcase": 1e-7},
            "bore.taper_crankcase",
            "replaces",
        ),
        ({"bore.profile_table": ((0.0, 0.0), (0.02, 1e-6))}, "bore.profile_table", "bore.length"),
        ({"bore.profile_table": ((1e-3, 0.0), (LB, 1e-6))}, "bore.profile_table", "ζ = 0"),
        ({"bore.taper_crankcase": -4.5e-6}, "bore.taper_crankcase", "must have a gap"),
        (
            {"thermal.bore_temperature_crankcase": 60.0},
            "thermal.bore_temperature_crankcase",
            "used only",
        ),
    ],
)
def test_bad_bores_name_field_value_and_rule(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError, match=rule) as info:
        Case().replace(changes)
    assert info.value.field == field


def test_a_bore_round_trips_through_a_case_file(tmp_path: Path) -> None:
    path = Path(str(tmp_path)) / "bore.toml"
    case = Case().replace({"bore.taper_head": 0.1e-6, "bore.taper_crankcase": 1e-6})
    case.to_toml(path)
    assert Case.from_toml(path) == case


def test_the_bindings_refuse_what_a_bore_profile_cannot_use() -> None:
    # The instantaneous jfo film has no content history for the bore's squeeze; a stepper
    # with a bore needs each step's displacement.
    bore = [(0.0, 0.0), (LB, 1e-6)]
    with pytest.raises(CaseError) as info:
        FilmSolver(8, 8, "jfo").solve(**film_inputs(sliding_speed=1.0), bore_profile=bore)
    assert info.value.field == "bore_profile"
    case = Case().replace({**COARSE, "bore.taper_crankcase": 1e-6})
    stepper = CaseMap(case).stepper
    stepper.set_state(0.0, 0.0)
    step = {
        "crank_angle": 0.1,
        "dt": 1e-5,
        "sliding_speed": 1.0,
        "band_end": L,
        "p_top": 2e5,
        "p_bottom": 1e5,
        "axial_force": 10.0,
        "tan_beta": 0.01,
    }
    with pytest.raises(CaseError) as info:
        stepper.step(**step)
    assert info.value.field == "displacement"
    assert stepper.step(**step, displacement=1e-5)["min_film"] > 0.0


# -- the thermal taper ----------------------------------------------------------------------


def test_the_bores_two_temperatures_give_the_expansion_laws_taper() -> None:
    # A cast-iron bore at 75 °C at its head end and 55 °C at its crankcase end, the piston
    # at 85 °C, assembled at 20 °C: each end's hot radius is (R + C)(1 + α ΔT), the
    # piston's R (1 + α ΔT), written out here.
    case = Case().replace(
        {
            **IRON,
            "thermal.piston_temperature": 85.0,
            "thermal.bore_temperature": 75.0,
            "thermal.bore_temperature_crankcase": 55.0,
        }
    )
    r, c, a = 11.5e-3, 4e-6, 10.5e-6
    piston = r * (1 + a * (85.0 - 20.0))
    head = (r + c) * (1 + a * (75.0 - 20.0)) - piston
    crankcase = (r + c) * (1 + a * (55.0 - 20.0)) - piston
    assert case.hot_clearance == pytest.approx(head, rel=1e-12)
    assert case.hot_clearance_crankcase == pytest.approx(crankcase, rel=1e-12)
    # The head end's change is the skirt's uniform shift; the bore carries the rest, linear
    # from 0 at the head end to crankcase − head = (R + C) α (55 − 75) = −2.416 µm.
    table = case.bore_profile()
    assert table is not None and len(table) == 2
    assert table[0] == (0.0, 0.0)
    assert table[1][0] == LB
    assert table[1][1] == pytest.approx(crankcase - head, rel=1e-9)
    assert table[1][1] == pytest.approx(-2.41584e-6, rel=1e-5)
    # It adds to a given taper.
    both = case.replace({"bore.taper_crankcase": 1e-6})
    got = both.bore_profile()
    assert got is not None and got[1][1] == pytest.approx(1e-6 + crankcase - head, rel=1e-9)
    # Uniform temperatures: no taper, the crankcase end's clearance is the head end's.
    uniform = case.replace({"thermal.bore_temperature_crankcase": None})
    assert uniform.bore_profile() is None
    assert uniform.hot_clearance_crankcase == uniform.hot_clearance
    assert Case().hot_clearance_crankcase == Case().piston.clearance


def test_the_summary_reports_the_running_clearance_at_each_end() -> None:
    case = Case().replace(
        {
            **COARSE,
            **IRON,
            "thermal.piston_temperature": 70.0,
            "thermal.bore_temperature": 70.0,
            "thermal.bore_temperature_crankcase": 60.0,
        }
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate(case)
    assert res.summary.running_clearance == case.hot_clearance
    assert res.summary.running_clearance_crankcase == case.hot_clearance_crankcase
    # (R + C) α (60 − 70) less at the crankcase end.
    drop = (11.5e-3 + 4e-6) * 10.5e-6 * 10.0
    assert case.hot_clearance - case.hot_clearance_crankcase == pytest.approx(drop, rel=1e-9)


def test_a_crankcase_end_that_seizes_names_its_temperature() -> None:
    with pytest.raises(CaseError, match="seizes") as info:
        Case().replace(
            {
                **IRON,
                "thermal.piston_temperature": 80.0,
                "thermal.bore_temperature": 80.0,
                "thermal.bore_temperature_crankcase": 40.0,
            }
        )
    assert info.value.field == "thermal.bore_temperature_crankcase"


# -- a uniform bore deviation is a clearance change -------------------------------------------


def _summaries(changes: dict[str, object], d: float) -> tuple[object, object]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bore = simulate(
            Case().replace({**changes, "bore.taper_head": d, "bore.taper_crankcase": d})
        )
        wider = simulate(Case().replace({**changes, "piston.clearance": 4e-6 + d}))
    assert bore.converged and wider.converged
    return bore.summary, wider.summary


def test_a_uniform_bore_deviation_is_a_clearance_change_gumbel() -> None:
    """The settled cycle of a bore 0.6 µm wider everywhere is that of a 4.6 µm clearance.
    Settled to 1e-9 C so that the two settlings (whose steps scale with piston.clearance)
    stop at the same orbit: measured 1.1e-14 (power), 2e-14 (leakage), 6e-14 (min film)
    relative; tolerance 1e-11."""
    a, b = _summaries(
        {**COARSE, "numerics.periodic_tol": 1e-9, "numerics.verdict_check": "off"}, 0.6e-6
    )
    for name in ("friction_power", "oil_leakage", "oil_inflow", "min_film"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-11), name


def test_a_uniform_bore_deviation_is_a_clearance_change_jfo() -> None:
    """jfo: the same, to the mass-conserving film's own tolerances, which are relative to
    piston.clearance (its active-set steps accept a complementarity violation below 1e-6
    of the clearance, and this cycle accepts 9.7e-7; the cavity's content is a slow mode
    of the settling): one cycle from the same state measured within 1.7e-6, the settled
    cycles 7e-8 (power), 5e-8 (leakage), 1.4e-6 (min film); tolerance 1e-5 (an error in
    the gap, e.g. a bore read at the wrong place, is of the order of δ/C = 0.1). A
    narrower bore (−0.4 µm), so that the orbit stays inside the nominal box
    |e| < piston.clearance the stepper checks; a thicker oil for the settled cycle."""
    jfo = {**COARSE, "numerics.cavitation": "jfo", "numerics.verdict_check": "off"}
    d = -0.4e-6
    bore = Case().replace({**jfo, "bore.taper_head": d, "bore.taper_crankcase": d})
    wider = Case().replace({**jfo, "piston.clearance": 4e-6 + d})
    one = [CaseMap(c).run((1e-6, -1e-6, 0.0, 0.0)) for c in (bore, wider)]
    for name in ("e_top", "force", "friction_force", "min_film", "leakage", "inflow"):
        x, y = one[0][name], one[1][name]
        assert np.max(np.abs(x - y)) <= 1e-5 * np.max(np.abs(y)), name
    a, b = _summaries({**jfo, "oil.viscosity": 3e-2, "numerics.periodic_tol": 1e-10}, d)
    for name in ("friction_power", "oil_leakage", "oil_inflow", "min_film"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-5), name


# -- the film on a tapered bore against a 1-D slider in the bore's frame ---------------------


def slider(
    h0: float, b: float, z1: float, mu: float, u: float, p0: float, p1: float
) -> tuple[Callable[[np.ndarray], np.ndarray], float, float]:
    """The axisymmetric film of a centred, straight piston on a bore whose gap is linear,
    ``h = h0 + b z`` over the band, solved in the bore's frame: there the gap is still, the
    piston's surface slides at ``u``, so the flux per unit circumference
    ``q = u h/2 − h³ p'/(12 μ)`` is uniform (``∂h/∂t = 0``), ``p' = 6 μ u/h² − 12 μ q/h³``,
    with ``q`` from ``p(z1) − p(0) = p1 − p0``, in closed form. Returns ``p(z)``, ``q`` and
    the friction on the piston per unit circumference, ``∫ (−(h/2) p' − μ u/h) dz``."""
    h1 = h0 + b * z1

    def i2(h: np.ndarray | float) -> np.ndarray | float:  # ∫_0 dz/h²
        return (1.0 / h0 - 1.0 / h) / b

    def i3(h: np.ndarray | float) -> np.ndarray | float:  # ∫_0 dz/h³
        return (1.0 / h0**2 - 1.0 / h**2) / (2.0 * b)

    q = (6 * mu * u * i2(h1) - (p1 - p0)) / (12 * mu * i3(h1))

    def p(z: np.ndarray) -> np.ndarray:
        h = h0 + b * z
        return np.asarray(p0 + 6 * mu * u * i2(h) - 12 * mu * q * i3(h))

    log = math.log(h1 / h0) / b
    friction = -0.5 * (6 * mu * u * log - 12 * mu * q * float(i2(h1))) - mu * u * log
    return p, q, friction


@pytest.mark.parametrize("u", [-3.0, 3.0])
@pytest.mark.parametrize("crown", [0.0, 6.0e-3])
def test_a_tapered_bore_matches_the_1d_slider(u: float, crown: float) -> None:
    # 1.5 µm more clearance toward the crankcase over the bore; the band lies in the bore.
    head, end = 0.2e-6, 1.7e-6
    slope = (end - head) / LB
    bore = [(0.0, head), (LB, end)]
    inputs = film_inputs(sliding_speed=u, p_top=3e5, p_bottom=1e5)
    c, mu = inputs["clearance"], inputs["viscosity"]
    p_exact, q, friction = slider(c + head + slope * crown, slope, L, mu, u, 3e5, 1e5)
    z_fine = np.linspace(0.0, L, 20_001)
    wedge = float(np.max(np.abs(p_exact(z_fine) - np.linspace(3e5, 1e5, len(z_fine)))))
    perr, ferr, qerr = [], [], []
    for n_z in (12, 24, 48):
        sol = FilmSolver(8, n_z, "none").solve(
            **inputs, bore_profile=bore, crown_position=crown, return_pressure=True
        )
        assert sol.pressure is not None
        z = np.linspace(0.0, L, n_z)
        assert np.ptp(sol.pressure, axis=0).max() < 1e-9 * wedge  # axisymmetric
        perr.append(float(np.max(np.abs(sol.pressure[0] - p_exact(z)))) / wedge)
        ferr.append(
            abs(sol.friction_force - 2 * math.pi * R * friction) / abs(2 * math.pi * R * friction)
        )
        flow = 2 * math.pi * R * q  # relative to the bore, the same at both ends
        qerr.append(max(abs(sol.flow_top - flow), abs(sol.flow_bottom - flow)) / abs(flow))
    # Achieved (U = ±3, crown 0 and 6 mm; the wedge is 2.2-2.7 MPa): pressure 3.6e-4,
    # 8.4e-5, 2.0e-5 of the wedge (order 2.1), friction 9.2e-6 and flows 7.5e-5 on the
    # finest grid. Tolerances: order > 1.8, finest pressure < 4e-5, friction < 2e-5,
    # flows < 1.5e-4.
    orders = [math.log2(perr[i] / perr[i + 1]) for i in range(2)]
    assert min(orders) > 1.8, perr
    assert perr[-1] < 4e-5, perr
    assert ferr[-1] < 2e-5, ferr
    assert qerr[-1] < 1.5e-4, qerr
    assert wedge > 1e6  # the taper's wedge is not small against the 0.2 MPa drop


@pytest.mark.parametrize("u", [-3.0, 3.0])
def test_a_bore_taper_and_a_skirt_taper_wedge_in_opposite_senses(u: float) -> None:
    # The same gap h(z) = C + b z over the band, once from the skirt (δ(z) = b z) and once
    # from the bore (δ_b(ζ) = b ζ, crown at TDC), equal end pressures: the skirt's wedge is
    # −6 μ U b, the bore's (its Couette term with its sliding squeeze 12 μ U b) +6 μ U b, so
    # the gauge pressures are exact opposites. Nothing in the kernel is written to make them
    # so: they fall out of the stencil (measured to 3e-15 of the wedge, 3 MPa).
    b = 1.5e-6 / LB
    inputs = film_inputs(sliding_speed=u, p_top=2e5, p_bottom=2e5)
    skirt = FilmSolver(16, 24, "none").solve(
        **inputs, profile=[(0.0, 0.0), (L, b * L)], return_pressure=True
    )
    bore = FilmSolver(16, 24, "none").solve(
        **inputs, bore_profile=[(0.0, 0.0), (LB, b * LB)], crown_position=0.0, return_pressure=True
    )
    assert skirt.pressure is not None and bore.pressure is not None
    gs, gb = skirt.pressure - 2e5, bore.pressure - 2e5
    scale = float(np.max(np.abs(gs)))
    assert scale > 1e4
    assert np.max(np.abs(gs + gb)) < 1e-9 * scale
    # The skirt opening toward the crankcase lifts the film on the down-stroke (U > 0: the
    # bore drags oil toward the crown, into the narrowing gap); the bore's taper on the
    # up-stroke.
    mid = gs[0, 12]
    assert (mid > 0) == (u > 0)
    assert (gb[0, 12] > 0) == (u < 0)


def test_the_crowns_swept_oil_over_a_tapered_bore_sums_to_zero_over_the_cycle() -> None:
    """Over one cycle, whatever the lateral motion, the flow relative to the bore at the
    crown and the inflow relative to the crown differ only by the oil the crown sweeps,
    which sums to zero over a periodic stroke: the kernel takes it as the exact integral of
    the cross-section over the tapered bore, ``2πR ∫ (C + δ_b(s)) ds``. So the cycle means of
    ``flow_top`` and ``inflow`` agree (the rest, the rectangle rule of the smooth periodic
    ``U A``, is spectrally small): measured equal to the digits. With the end value of the
    cross-section times the displacement instead they would differ by
    ``πR b Σ Δs² / T``, 19 % of the leakage here; tolerance 1e-6 of the leakage."""
    case = Case().replace({**COARSE, "bore.taper_crankcase": 1e-6})
    cm = CaseMap(case)
    cm.run((0.5e-6, -0.3e-6, 0.0, 0.0))
    # The second cycle: its first step knows the displacement before it (a fresh stepper's
    # first step has no last displacement and converts with the speed).
    out = cm.run((0.5e-6, -0.3e-6, 0.0, 0.0))
    mean_flow, mean_in = float(np.mean(out["flow_top"])), float(np.mean(out["inflow"]))
    leak = abs(float(np.mean(out["leakage"])))
    assert abs(mean_flow - mean_in) < 1e-6 * leak, (mean_flow, mean_in, leak)
    # What the end-value conversion would leave (the estimate above): not small.
    s = cm.drive.motion.displacement
    ds = np.diff(np.concatenate([[s[-1]], s]))
    b = 1e-6 / LB
    bias = math.pi * R * b * float(np.sum(ds**2)) * case.operating.speed
    assert bias > 0.1 * leak
