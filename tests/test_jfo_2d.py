"""A 2-D mass-conserving benchmark with sliding and eccentricity: the kernel's
``cavitation="jfo"`` film, steady and over a squeezing, sliding transient, against an
independent Elrod–Adams solver written here in numpy.

Why not a published solution: the kernel's film lives on the piston's band, periodic in θ
and bounded in ``z``, with the sliding along the bounded direction and the gap
``C − e(z) cos θ + δ(z) + δ₂ cos 2θ``. The published 2-D JFO benchmarks do not map onto
it: the journal bearing of Ausas, Jai & Buscaglia (J. Tribol. 131, 2009) slides along its
periodic direction, and the textured sliders of the mass-conserving literature need a gap
(dimples, pockets) the band cannot represent. So the oracle is a second solver of the
same continuum problem, built differently:

- the universal variable of Elrod–Adams with the switch function (a node is full,
  ``p = p_cav + Φ`` with ``Φ ≥ 0`` and oil fraction 1, or cavitated, ``p = p_cav`` with
  fraction ``1 + Φ < 1``), solved by red–black Gauss–Seidel with over-relaxation of the
  full-film pressure (the kernel: semismooth Newton on ``(P, r)`` with band LU);
- the full ring (the kernel: the half ring with symmetry);
- face conductances from the mean of the nodal ``h³`` (the kernel: the exact face ``h³``),
  the Couette flux upwinded as the nodal content ``θ h`` of the upwind node (the kernel:
  the exact face gap times the upwind fraction).

Both discretise ``∂z(−(U/2) θ h) − ∇·(h³ ∇p)/(12 μ) = 0`` (docs/theory.md, piston frame)
with ``p ≥ p_cav``, ``θ ≤ 1``, complementarity, both ends flooded at their pressures. They
differ at O(Δ) in the cavity and O(Δ²) in the full film, so their differences must shrink
at those rates as the grid is refined — pressure, cavity extent, oil content, end flows
and the film force — while each conserves oil exactly in its own discretisation. Over a
transient (implicit Euler, the positions held in the fluxes of a step, as in the kernel)
the differences are first order in the step and the grid together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from pistondyn import FilmSolver

R = 11.5e-3  # m, piston radius
C = 4e-6  # m, radial clearance
MU = 5e-3  # Pa·s
L = 22e-3  # m, piston length = band (the skirt in the bore)
GRIDS = ((24, 9), (48, 17), (96, 33))


@dataclass(frozen=True)
class Film:
    """A steady film on the node grid of the kernel: ``θ_i = 2πi/n_θ``, ``z_j = j L/(n_z−1)``.
    Pressures absolute (Pa), ``fraction`` the oil fraction θ (-), ``flow_top`` the axial flow
    through the first interior face relative to the bore (m³/s, ``+z``), ``force`` the
    lateral film force ``−∫∫ p cos θ dA`` (N, ``+x``)."""

    pressure: np.ndarray
    fraction: np.ndarray
    flow_top: float
    flow_bottom: float
    force: float


def elrod_adams(
    n_theta: int,
    n_z: int,
    *,
    e_top: float,
    e_bottom: float,
    sliding_speed: float,
    p_top: float,
    p_bottom: float,
    p_cav: float,
    omega: float = 1.7,
    tol: float = 1e-12,
) -> Film:
    """The independent steady Elrod–Adams solution (SI units, ``+x`` the thrust side, the
    piston's axial speed ``sliding_speed`` toward ``+z``; see the module docstring)."""
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    z = np.linspace(0.0, L, n_z)
    dth, dz = 2 * np.pi / n_theta, L / (n_z - 1)
    h = C - np.outer(np.cos(theta), e_top + (e_bottom - e_top) * z / L)  # (n_θ, n_z)
    k = h**3 / (12 * MU)
    k_z = 0.5 * (k[:, 1:] + k[:, :-1])  # faces j + 1/2
    k_t = 0.5 * (k + np.roll(k, -1, axis=0))  # faces i + 1/2
    # Cell balance of node (i, j), cell RΔθ × Δz: Σ c_nb (p − p_nb) + a (θh − (θh)_up) = 0.
    c_n, c_s = np.zeros_like(h), np.zeros_like(h)
    c_n[:, 1:-1] = R * dth * k_z[:, 1:] / dz
    c_s[:, 1:-1] = R * dth * k_z[:, :-1] / dz
    c_e = dz * k_t / (R * dth)
    c_w = np.roll(c_e, 1, axis=0)
    c_sum = c_n + c_s + c_e + c_w
    a = R * dth * abs(sliding_speed) / 2
    up = 1 if sliding_speed > 0 else -1  # the Couette flux −U/2 comes from node j + up
    ii, jj = np.meshgrid(np.arange(n_theta), np.arange(n_z), indexing="ij")
    interior = (jj > 0) & (jj < n_z - 1)
    colours = [interior & ((ii + jj) % 2 == c) for c in (0, 1)]
    p = np.maximum(np.tile(np.linspace(p_top, p_bottom, n_z), (n_theta, 1)), p_cav)
    frac = np.ones_like(h)
    scale = max(p_top, p_bottom) - p_cav
    for _ in range(100_000):
        change = 0.0
        for mask in colours:
            g = p - p_cav
            s = c_e * np.roll(g, -1, axis=0) + c_w * np.roll(g, 1, axis=0)
            s[:, 1:-1] += c_n[:, 1:-1] * g[:, 2:] + c_s[:, 1:-1] * g[:, :-2]
            upwind = np.roll(frac * h, -up, axis=1)
            phi = (s - a * (h - upwind)) / c_sum  # the full-film candidate
            full = phi >= 0  # the switch: else the node is cavitated, θ from its balance
            new_p = np.where(full, p_cav + np.maximum(0.0, (1 - omega) * g + omega * phi), p_cav)
            new_f = np.where(full, 1.0, np.clip((upwind + s / a) / h, 0.0, 1.0))
            change = max(
                change,
                float(np.max(np.abs(new_p - p)[mask])) / scale,
                float(np.max(np.abs(new_f - frac)[mask])),
            )
            p, frac = np.where(mask, new_p, p), np.where(mask, new_f, frac)
        if change < tol:
            break
    else:
        raise AssertionError("the Elrod–Adams iteration did not converge")

    def flow(j: int) -> float:
        """Through the face j + 1/2: piston frame, plus the bore's ``U·2πRC`` (the ring's
        mean gap is C at any eccentricity)."""
        source = j + 1 if sliding_speed > 0 else j
        couette = -(sliding_speed / 2) * frac[:, source] * h[:, source]
        poiseuille = -k_z[:, j] * (p[:, j + 1] - p[:, j]) / dz
        return float(np.sum(R * dth * (couette + poiseuille))) + sliding_speed * 2 * math.pi * R * C

    weights = np.r_[0.5, np.ones(n_z - 2), 0.5] * dz * R * dth  # trapezoid in z
    force = -float(np.sum(p * np.cos(theta)[:, None] * weights[None, :]))
    return Film(p, frac, flow(0), flow(n_z - 2), force)


def kernel(n_theta: int, n_z: int, **state: float) -> Film:
    sol = FilmSolver(n_theta, n_z, "jfo").solve(
        radius=R,
        clearance=C,
        viscosity=MU,
        piston_length=L,
        band_end=L,
        pin_z=L / 2,
        e_top=state["e_top"],
        e_bottom=state["e_bottom"],
        de_top=0.0,
        de_bottom=0.0,
        sliding_speed=state["sliding_speed"],
        p_top=state["p_top"],
        p_bottom=state["p_bottom"],
        cavity_pressure=state["p_cav"],
        return_pressure=True,
    )
    assert sol.pressure is not None and sol.content is not None
    return Film(sol.pressure, sol.content, sol.flow_top, sol.flow_bottom, sol.force)


CASES = {
    # A tilted piston on its up-stroke, crown pressure above the crankcase's.
    "up-stroke, pressure drop": {
        "e_top": 0.5 * C,
        "e_bottom": -0.3 * C,
        "sliding_speed": -3.0,
        "p_top": 3e5,
        "p_bottom": 1.2e5,
        "p_cav": 1e5,
    },
    # Tilted the other way round on the down-stroke, equal end pressures.
    "down-stroke, equal ends": {
        "e_top": -0.6 * C,
        "e_bottom": 0.6 * C,
        "sliding_speed": 3.0,
        "p_top": 1.2e5,
        "p_bottom": 1.2e5,
        "p_cav": 1e5,
    },
}


@pytest.mark.parametrize("name", list(CASES))
def test_steady_jfo_converges_with_an_independent_elrod_adams_solver(name: str) -> None:
    state = CASES[name]
    d_p, d_frac, d_flow, d_force = [], [], [], []
    for n_theta, n_z in GRIDS:
        ours = kernel(n_theta, n_z, **state)
        ref = elrod_adams(n_theta, n_z, **state)
        peak = float(np.max(ours.pressure)) - state["p_cav"]
        # Both cavitate: a third of the band (achieved 29–34 % of the nodes).
        cavity = ours.fraction < 1 - 1e-6
        assert 0.2 < float(np.mean(cavity)) < 0.45
        # The cavity extent: the same nodes are cavitated in both (achieved on every grid).
        assert np.array_equal(cavity, ref.fraction < 1 - 1e-6), (n_theta, n_z)
        # Each conserves oil in its own discretisation: what enters leaves (achieved
        # 7e-16 for the kernel, 1.4e-13 for the iteration stopped at 1e-12; tolerance 1e-12).
        assert ours.flow_top == pytest.approx(ours.flow_bottom, rel=1e-12)
        assert ref.flow_top == pytest.approx(ref.flow_bottom, rel=1e-12)
        d_p.append(float(np.max(np.abs(ours.pressure - ref.pressure))) / peak)
        d_frac.append(float(np.max(np.abs(ours.fraction - ref.fraction))))
        d_flow.append(abs(ours.flow_top / ref.flow_top - 1))
        d_force.append(abs(ours.force / ref.force - 1))
    ratios = {
        key: np.asarray(v[:-1]) / np.asarray(v[1:])
        for key, v in (("p", d_p), ("fraction", d_frac), ("flow", d_flow), ("force", d_force))
    }
    # Second order in the full film's pressure, the flows and the force, first in the
    # cavity's oil content (the upwinded Couette transport). Achieved ratios per halving
    # (up-stroke; down-stroke): pressure 3.86, 3.98; 3.74, 3.76 — flow 3.43, 3.25; 3.59,
    # 3.86 — force 3.92, 3.98; 3.66, 3.90 — content 1.96, 1.99; 1.92, 1.95. Bounds: 3.0 and
    # 1.8.
    for key in ("p", "flow", "force"):
        assert np.all(ratios[key] > 3.0), (key, ratios[key])
    assert np.all(ratios["fraction"] > 1.8), ratios["fraction"]
    # Finest grid (96×33), achieved (up-stroke; down-stroke): pressure 3.9e-4; 2.3e-3 of
    # the peak, content 0.0061; 0.011, flow 7.1e-6; 2.7e-5, force 2.8e-4; 1.1e-3.
    # Tolerances 1.5× the worse case.
    assert d_p[-1] < 3.5e-3 and d_frac[-1] < 1.7e-2
    assert d_flow[-1] < 4e-5 and d_force[-1] < 1.7e-3


@pytest.mark.parametrize("name", list(CASES))
def test_the_benchmark_tells_a_mass_conserving_film_from_swift_stieber(name: str) -> None:
    # The guard that the comparison above has teeth: Swift–Stieber (cavity at the same
    # constant pressure) carries nearly the same pressure field — within 0.46 % and 0.59 %
    # of the peak of the Elrod–Adams one at 96×33 — but not the same oil: its end flows
    # differ by 23 % and 26 % (the film that ruptures is not the film that reforms), where
    # both mass-conserving solvers balance to 1e-12 and agree to 3e-5. Bound: 10 %.
    state = CASES[name]
    ref = elrod_adams(96, 33, **state)
    sol = FilmSolver(96, 33, "reynolds").solve(
        radius=R,
        clearance=C,
        viscosity=MU,
        piston_length=L,
        band_end=L,
        pin_z=L / 2,
        e_top=state["e_top"],
        e_bottom=state["e_bottom"],
        de_top=0.0,
        de_bottom=0.0,
        sliding_speed=state["sliding_speed"],
        p_top=state["p_top"],
        p_bottom=state["p_bottom"],
        cavity_pressure=state["p_cav"],
        cavitation_threshold="cavity_pressure",
        return_pressure=True,
    )
    assert sol.pressure is not None
    peak = float(np.max(ref.pressure)) - state["p_cav"]
    assert float(np.max(np.abs(sol.pressure - ref.pressure))) < 0.01 * peak
    assert abs(sol.flow_top / sol.flow_bottom - 1) > 0.1


def elrod_adams_step(
    n_theta: int,
    n_z: int,
    content: np.ndarray,
    pressure: np.ndarray,
    *,
    e_top: float,
    e_bottom: float,
    v_top: float,
    v_bottom: float,
    dt: float,
    sliding_speed: float,
    p_top: float,
    p_bottom: float,
    p_cav: float,
    omega: float = 1.7,
    tol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One implicit Euler step of the independent Elrod–Adams film from the content
    heights ``m = θ h`` (m) at the positions ``e``, the piston moving laterally at ``v``
    (m/s) with the positions held in the fluxes, as in the kernel: the cell balance
    ``A (m′ − m)/Δt + Σ c_nb (p − p_nb) + a (m′ − m′_up) = 0`` with ``m′ = h′ = h + Δt ∂h/∂t``
    where full. Returns the pressure (Pa), the content after the step and the gap after it
    (m). Red–black SOR warm-started from ``pressure``."""
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    z = np.linspace(0.0, L, n_z)
    dth, dz = 2 * np.pi / n_theta, L / (n_z - 1)
    cos = np.cos(theta)[:, None]
    h = C - cos * (e_top + (e_bottom - e_top) * z / L)[None, :]
    h_new = h - dt * cos * (v_top + (v_bottom - v_top) * z / L)[None, :]
    k = h**3 / (12 * MU)
    k_z = 0.5 * (k[:, 1:] + k[:, :-1])
    k_t = 0.5 * (k + np.roll(k, -1, axis=0))
    c_n, c_s = np.zeros_like(h), np.zeros_like(h)
    c_n[:, 1:-1] = R * dth * k_z[:, 1:] / dz
    c_s[:, 1:-1] = R * dth * k_z[:, :-1] / dz
    c_e = dz * k_t / (R * dth)
    c_w = np.roll(c_e, 1, axis=0)
    c_sum = c_n + c_s + c_e + c_w
    a = R * dth * abs(sliding_speed) / 2
    up = 1 if sliding_speed > 0 else -1
    store = R * dth * dz / dt
    ii, jj = np.meshgrid(np.arange(n_theta), np.arange(n_z), indexing="ij")
    interior = (jj > 0) & (jj < n_z - 1)
    colours = [interior & ((ii + jj) % 2 == c) for c in (0, 1)]
    p = pressure.copy()
    m = np.where(interior, np.minimum(content, h_new), h_new)  # the ends flooded
    scale = max(p_top, p_bottom) - p_cav
    for _ in range(100_000):
        change = 0.0
        for mask in colours:
            g = p - p_cav
            s = c_e * np.roll(g, -1, axis=0) + c_w * np.roll(g, 1, axis=0)
            s[:, 1:-1] += c_n[:, 1:-1] * g[:, 2:] + c_s[:, 1:-1] * g[:, :-2]
            upwind = np.roll(m, -up, axis=1)
            phi = (s - a * (h_new - upwind) - store * (h_new - content)) / c_sum
            full = phi >= 0
            new_p = np.where(full, p_cav + np.maximum(0.0, (1 - omega) * g + omega * phi), p_cav)
            cavity_m = (s + a * upwind + store * content) / (a + store)
            new_m = np.where(full, h_new, np.clip(cavity_m, 0.0, h_new))
            change = max(
                change,
                float(np.max(np.abs(new_p - p)[mask])) / scale,
                float(np.max(np.abs(new_m - m)[mask])) / C,
            )
            p, m = np.where(mask, new_p, p), np.where(mask, new_m, m)
        if change < tol:
            break
    else:
        raise AssertionError("the Elrod–Adams step did not converge")
    return p, m, h_new


def test_a_squeezing_sliding_transient_converges_with_the_independent_solver() -> None:
    # The dynamics the "no settled orbit" finding rests on, in 2-D: from a flooded band the
    # tilted piston slides toward the crown at 3 m/s while it moves toward the anti-thrust
    # side (crown 0.8 mm/s, skirt bottom 0.4 mm/s) for 2 ms; the cavity forms and moves.
    # The kernel (FilmSolver, one implicit step at a time, its content carried) against
    # the implicit Euler Elrod–Adams above, Δt refined with the grid (6, 12, 18 steps).
    state = CASES["up-stroke, pressure drop"]
    v_top, v_bottom, duration = -8e-4, -4e-4, 2e-3
    grids = (((24, 9), 6), ((48, 17), 12), ((72, 25), 18))
    d_p, d_force, d_volume, d_frac = [], [], [], []
    for (n_theta, n_z), steps in grids:
        dt = duration / steps
        solver = FilmSolver(n_theta, n_z, "jfo")
        theta = 2 * np.pi * np.arange(n_theta) / n_theta
        z = np.linspace(0.0, L, n_z)
        e_t, e_b = state["e_top"], state["e_bottom"]
        content = C - np.cos(theta)[:, None] * (e_t + (e_b - e_t) * z / L)[None, :]
        pressure = np.tile(np.linspace(state["p_top"], state["p_bottom"], n_z), (n_theta, 1))
        fraction: np.ndarray | None = None
        for _ in range(steps):
            sol = solver.solve(
                radius=R,
                clearance=C,
                viscosity=MU,
                piston_length=L,
                band_end=L,
                pin_z=L / 2,
                e_top=e_t,
                e_bottom=e_b,
                de_top=v_top,
                de_bottom=v_bottom,
                sliding_speed=state["sliding_speed"],
                p_top=state["p_top"],
                p_bottom=state["p_bottom"],
                cavity_pressure=state["p_cav"],
                content=fraction,
                dt=dt,
                return_pressure=True,
            )
            fraction = sol.content
            pressure, content, gap = elrod_adams_step(
                n_theta,
                n_z,
                content,
                pressure,
                e_top=e_t,
                e_bottom=e_b,
                v_top=v_top,
                v_bottom=v_bottom,
                dt=dt,
                sliding_speed=state["sliding_speed"],
                p_top=state["p_top"],
                p_bottom=state["p_bottom"],
                p_cav=state["p_cav"],
            )
            e_t, e_b = e_t + v_top * dt, e_b + v_bottom * dt
        assert sol.pressure is not None and fraction is not None and sol.oil_volume is not None
        ref_fraction = content / gap
        # A third of the band cavitated, the same nodes in both (achieved on every grid).
        cavity = fraction < 1 - 1e-6
        assert 0.25 < float(np.mean(cavity)) < 0.4
        assert np.array_equal(cavity, ref_fraction < 1 - 1e-6), (n_theta, n_z)
        cell = R * (2 * np.pi / n_theta) * L / (n_z - 1)
        weights = np.r_[0.5, np.ones(n_z - 2), 0.5][None, :] * cell
        force = -float(np.sum(pressure * np.cos(theta)[:, None] * weights))
        volume = float(np.sum(content[:, 1:-1])) * cell  # the interior cells' oil
        peak = float(np.max(sol.pressure)) - state["p_cav"]
        d_p.append(float(np.max(np.abs(sol.pressure - pressure))) / peak)
        d_force.append(abs(sol.force / force - 1))
        d_volume.append(abs(sol.oil_volume / volume - 1))
        d_frac.append(float(np.max(np.abs(fraction - ref_fraction))))
    # First order in Δt and in the upwinded transport: the differences shrink at observed
    # orders (per grid ratio 2, then 1.5) — pressure 1.27, 1.18; force 1.21, 1.15; oil
    # volume 0.87, 0.94 (achieved); bounds 0.75. The largest content difference, at the
    # cavity's front, shrinks more slowly (0.0045, 0.0026, 0.0023: orders 0.77, 0.29).
    spacing = np.log([2.0, 1.5])
    for name, d in (("pressure", d_p), ("force", d_force), ("volume", d_volume)):
        orders = np.log(np.asarray(d[:-1]) / np.asarray(d[1:])) / spacing
        assert np.all(orders > 0.75), (name, orders)
    assert d_frac[0] > d_frac[1] > d_frac[2]
    # The finest (72×25, 18 steps), achieved: pressure 5.0e-3 of the peak, force 4.7e-3,
    # oil volume 3.6e-4, content 2.3e-3; tolerances 1.5×.
    assert d_p[-1] < 7.5e-3 and d_force[-1] < 7e-3 and d_volume[-1] < 5.4e-4
    assert d_frac[-1] < 3.5e-3
