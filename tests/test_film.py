"""The film solver from Python: closed forms through the bindings, arrays, errors, threads."""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pistondyn
from conftest import MU, C, L, R, film_inputs
from pistondyn import FilmSolver


def test_parallel_piston_flow_and_friction_match_closed_forms() -> None:
    eps, u, p_top, p_bot = 0.5, 3.0, 1.4e6, 1.0e5
    sol = FilmSolver(72, 24, "none").solve(
        **film_inputs(e_top=eps * C, e_bottom=eps * C, sliding_speed=u, p_top=p_top)
    )
    dp = p_top - p_bot
    flow = math.pi * R * C * u + 2 * math.pi * R * C**3 * (1 + 1.5 * eps**2) * dp / (12 * MU * L)
    friction = math.pi * R * C * dp - 2 * math.pi * MU * u * R * L / (C * math.sqrt(1 - eps**2))
    assert sol.flow_bottom == pytest.approx(flow, rel=1e-10)
    assert sol.flow_top == pytest.approx(flow, rel=1e-10)
    assert sol.friction_force == pytest.approx(friction, rel=1e-10)
    assert sol.min_film == pytest.approx(C * (1 - eps), rel=1e-14)
    assert sol.min_film_theta == 0.0


def test_concentric_squeeze_force_in_physical_units() -> None:
    # F = -12 pi mu R^4 edot / C^3 [l - 2 tanh(l/2)], l = L/R (paper's nondimensional form).
    edot = 1e-4
    lb = L / R
    exact = -12 * math.pi * MU * R**4 * edot / C**3 * (lb - 2 * math.tanh(lb / 2))
    sol = FilmSolver(144, 48, "none").solve(**film_inputs(de_top=edot, de_bottom=edot))
    assert sol.force == pytest.approx(exact, rel=2e-3)
    assert sol.force < 0  # the squeeze film resists the motion


def test_pressure_array(busy: dict[str, float]) -> None:
    sol = FilmSolver(48, 16, "reynolds").solve(**busy, return_pressure=True)
    p = sol.pressure
    assert isinstance(p, np.ndarray)
    assert p.shape == (48, 16)
    assert p.dtype == np.float64
    assert np.all(p[:, 0] == busy["p_top"])
    assert np.all(p[:, -1] == busy["p_bottom"])
    z = np.linspace(0.0, busy["band_end"], 16)
    gas = busy["p_top"] + (busy["p_bottom"] - busy["p_top"]) * z / busy["band_end"]
    assert np.all(p >= gas - 1e-9 * busy["p_top"])
    assert np.all(np.isfinite(p))
    assert FilmSolver(48, 16).solve(**busy).pressure is None


@pytest.mark.parametrize("cavitation", ["none", "gumbel", "reynolds"])
def test_sor_agrees_with_direct(busy: dict[str, float], cavitation: str) -> None:
    tol = 1e-9
    d = FilmSolver(48, 16, cavitation, "direct").solve(**busy, return_pressure=True)
    s = FilmSolver(48, 16, cavitation, "sor", tol=tol).solve(**busy, return_pressure=True)
    assert d.pressure is not None and s.pressure is not None
    scale = np.max(np.abs(d.pressure - busy["p_bottom"]))
    assert np.max(np.abs(d.pressure - s.pressure)) <= 3 * tol * scale
    assert s.iterations > 10


def test_solver_properties_and_repr() -> None:
    s = FilmSolver(36, 12, "gumbel", "sor")
    assert (s.n_theta, s.n_z, s.cavitation, s.solver) == (36, 12, "gumbel", "sor")
    # One default cavitation model everywhere: the film solver's is the stepper's and the
    # case's.
    assert FilmSolver().cavitation == "gumbel"
    assert "FilmSolver(n_theta=36" in repr(s)
    assert "force=" in repr(s.solve(**film_inputs()))


def test_exception_hierarchy() -> None:
    assert issubclass(pistondyn.ContactError, pistondyn.PistondynError)
    assert issubclass(pistondyn.ConvergenceError, pistondyn.PistondynError)


def test_sor_non_convergence_raises(busy: dict[str, float]) -> None:
    s = FilmSolver(48, 16, "none", "sor", tol=1e-12, max_iter=3)
    with pytest.raises(pistondyn.ConvergenceError, match="did not converge after 3"):
        s.solve(**busy)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_theta": 7}, "n_theta = 7: must be even"),
        ({"n_theta": -4}, "n_theta = -4"),
        ({"n_z": 3}, "n_z = 3: must be >= 4"),
        ({"cavitation": "elrod"}, "cavitation = 'elrod': must be one of"),
        ({"solver": "lu"}, "solver = 'lu': must be one of"),
        ({"solver": "sor", "omega": 2.0}, "omega = 2: must lie in"),
        ({"solver": "sor", "tol": 0.0}, "tol = 0: must lie in"),
    ],
)
def test_bad_solver_options(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(pistondyn.CaseError, match=match) as info:
        FilmSolver(**kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError)
    assert info.value.field == match.split(" = ")[0]


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("radius", 0.0, "must be > 0"),
        ("clearance", -1e-6, "must be > 0"),
        ("viscosity", math.nan, "must be a finite number"),
        ("piston_length", math.inf, "must be a finite number"),
        ("band_end", 0.03, "must be <= piston_length"),
        ("sliding_speed", math.nan, "must be a finite number"),
        ("p_bottom", -math.inf, "must be a finite number"),
        ("clearance", 0.02, "must be < radius"),
    ],
)
def test_bad_film_input_names_field_value_rule(field: str, value: float, rule: str) -> None:
    with pytest.raises(ValueError, match=rule) as info:
        FilmSolver(24, 8).solve(**film_inputs(**{field: value}))
    assert str(info.value).startswith(f"{field} = ")


def test_eccentricity_beyond_clearance_is_a_contact() -> None:
    # The same kernel error (the film vanishes) is the same exception everywhere.
    with pytest.raises(pistondyn.ContactError, match=r"wall contact: film thickness") as info:
        FilmSolver(24, 8).solve(**film_inputs(e_bottom=1.0 * C))
    assert info.value.z == pytest.approx(L)
    assert info.value.h_min is not None and info.value.h_min <= 0.0
    assert info.value.crank_angle is None  # an instant, not a step


def test_grid_too_large_for_memory_is_a_clear_error() -> None:
    # 2000 × 2000 banded would ask for ~32 GB: refused before allocating, not an abort.
    with pytest.raises(pistondyn.CaseError, match=r"2000×2000 .*'banded'.*32\.0 GB"):
        FilmSolver(2000, 2000, "gumbel", "banded")


def test_overflowing_inputs_are_errors_not_nan() -> None:
    with pytest.raises(pistondyn.NumericalError, match="overflow"):
        FilmSolver(24, 8, "gumbel").solve(**film_inputs(viscosity=1e300, sliding_speed=3.0))
    with pytest.raises(pistondyn.CaseError, match="absolute pressure"):
        FilmSolver(24, 8).solve(**film_inputs(p_top=-1e5))


def test_arguments_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        FilmSolver().solve(*film_inputs().values())  # type: ignore[misc]


finite_bad = st.one_of(
    st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.floats(max_value=0.0)
)


@given(
    field=st.sampled_from(["radius", "clearance", "viscosity", "piston_length", "band_end"]),
    value=finite_bad,
)
def test_any_non_positive_or_non_finite_size_is_a_clear_error(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=f"^{field} = "):
        FilmSolver(16, 6, "reynolds").solve(**film_inputs(**{field: value}))


def test_concurrent_solves_from_threads_match_serial(busy: dict[str, float]) -> None:
    # The GIL is released during solves: run several solvers from threads at once.
    def run(scale: float) -> float:
        case = dict(busy, sliding_speed=busy["sliding_speed"] * scale)
        return FilmSolver(72, 24, "reynolds").solve(**case).force

    scales = [0.5, 1.0, 1.5, 2.0]
    serial = [run(s) for s in scales]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(run, scales))
    assert threaded == serial


LONG_SOR = """
import pistondyn, sys
import signal
# started from a background job, SIGINT is ignored: take Python's handler back
signal.signal(signal.SIGINT, signal.default_int_handler)
from conftest import film_inputs
s = pistondyn.FilmSolver(400, 200, "none", "sor", omega=0.02, tol=1e-15, max_iter=10**9)
print("start", flush=True)
try:
    s.solve(**film_inputs(sliding_speed=3.0, p_top=8e5, e_top=1e-6))
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(7)
"""


def test_a_long_kernel_solve_honours_ctrl_c(tmp_path: Path) -> None:
    # The GIL is released during the solve; the kernel polls Python's signal handlers.
    import signal
    import subprocess
    import sys
    import time

    tests = Path(__file__).resolve().parent
    proc = subprocess.Popen(
        [sys.executable, "-c", LONG_SOR],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(tests)},
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.0)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(timeout=30)
        assert code == 7, proc.stdout.read()
        assert time.monotonic() - t0 < 5.0
    finally:
        proc.kill()  # a child that missed the signal must not outlive the test
