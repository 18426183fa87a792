"""An independent secondary-dynamics stepper in numpy, written apart from the kernel.

It advances the piston of a case over one crank revolution from a state
``(e_top, e_bottom, v_top, v_bottom)`` (m, m/s; ``+x`` the thrust side) with the model of
docs/theory.md, written out here from the physics:

- the film: the full-ring dense numpy reference of the discretised Reynolds equation
  (:func:`test_reference.reference_pressure`, the paper's Eqs. 9–10), solved three times
  per step — the sliding and end pressures with the piston still, and a unit squeeze
  velocity of each end with no sliding and zero end pressures — so that the pressure is
  ``p = base + v_t top + v_b bottom`` (the Reynolds equation is linear in its sources);
- the loads (SI, N and N·m): ``F_h = −∫∫ p cos θ dA``, ``M_h = −∫∫ p cos θ (z − z_pin) dA``
  (trapezoid in z, rectangle in θ), the shear on the piston ``τ = −(h/2) ∂p/∂z − μU/h``
  on the axial faces (midpoint rule), ``F_f = ∫∫ τ dA``, ``M_f = −∫∫ τ R cos θ dA``;
  with Gümbel's rule the pressure below the gas line ``p_g(z) = p_top + (p_bottom −
  p_top) z/z1`` is replaced by ``p_g`` in all of them;
- the rod's side force ``T_x = −(F_gas + F_f − m a) tan β`` with the friction of the step;
- the equations of motion ``m ẍ_g = T_x + F_h``, ``I_g α̈ + m (z_g − z_pin) ẍ_g = M_h +
  M_f`` with ``I_g = I_pin − m (z_g − z_pin)²``, ``x_g`` the axis at the centre of mass,
  ``α = (e_b − e_t)/L`` (positive turns the skirt bottom toward ``+x``);
- the step of Kim (2003) §2.3: the positions held over the step, the film solved there,
  the new velocities implicit (backward Euler on the accelerations), the positions
  explicit ``e ← e + v Δt``; the step's inputs (sliding speed, band end, pressures,
  ``tan β``) at its end. The film loads are affine in the new velocities, so with
  ``cavitation = "none"`` the step is one 2×2 linear solve; with ``"gumbel"`` the clamp
  makes them piecewise affine and the set of clamped nodes is iterated until it is the
  one the solution has (then that linear solve is the exact solution);
- the minimum film at the new positions: ``C − max |e(z)|`` over the band (``e`` is linear
  in z, so at the crown or at the band's end; the straight skirt only).

The crank kinematics and the cylinder pressure are the package's
(:func:`pistondyn.kinematics.motion`, :func:`pistondyn.kinematics.cylinder_pressure`):
tests/test_kinematics.py checks them against independent numbers (derivatives of the
displacement, closed forms of the centred crank, the dead centres of an offset crank, the
polytropic law and the valve events). The gas force, the inertia, the wetted band and the
side force are computed here. Nothing else of the package is used: no kernel solve, no
stepper, no settling code.

Run as a script (``python independent.py < jobs.json > out.npz``) it steps the jobs on
its standard input — ``[{"case": Case.to_dict(), "start": [e_t, e_b, v_t, v_b]}, ...]`` —
and writes the series to its standard output as an ``.npz`` (``<job index>/<series>``).
tests/test_independent_stepper.py runs it so, with a single BLAS thread: each step is
three dense solves of 144 unknowns (24×8), 1.5 ms on one thread, and OpenBLAS's threads
on a loaded two-core machine made each solve 80× slower.
"""

from __future__ import annotations

import io
import json
import math
import sys
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pistondyn import Case
from pistondyn.kinematics import cylinder_pressure, motion
from test_reference import reference_pressure

Array = npt.NDArray[np.float64]

SERIES = (
    "e_top",
    "e_bottom",
    "v_top",
    "v_bottom",
    "force",
    "moment",
    "friction_force",
    "friction_moment",
    "side_force",
    "min_film",
    "clamped_fraction",
)
"""The per-step series :func:`cycle` records (the kernel's names where it has them):
the state after the step (m, m/s), the loads of the film solved in the step (N, N·m),
``T_x`` (N), the minimum film at the new positions (m) and the share of nodes Gümbel's
rule clamps."""


@dataclass(frozen=True)
class Drive:
    """The step inputs at the end of each crank step ``φ_k = (k + 1) 2π/steps`` (SI)."""

    phi: Array
    dt: float
    sliding_speed: Array
    """``U = ds/dt`` (m/s), ``+z`` toward the crankcase."""
    band_end: Array
    """``z1 = min(L, L_bore − s)`` (m)."""
    p_top: Array
    """Cylinder pressure (Pa, absolute)."""
    p_bottom: float
    """Suction (crankcase) pressure (Pa, absolute)."""
    axial_force: Array
    """``F_gas − m a`` (N, ``+z``), ``F_gas = (p_cyl − p_s) π R²``."""
    tan_beta: Array


def drive(case: Case) -> Drive:
    """The crank drive of ``case`` over one revolution of ``numerics.steps_per_cycle``."""
    steps = case.numerics.steps_per_cycle
    phi = (np.arange(steps) + 1.0) * (2.0 * math.pi / steps)
    mo = motion(case.crank, case.operating.speed, phi)
    p_cyl = cylinder_pressure(case, phi)
    p = case.piston
    p_s = case.suction_pressure
    gas = (p_cyl - p_s) * math.pi * p.radius**2
    return Drive(
        phi=phi,
        dt=1.0 / (case.operating.speed * steps),
        sliding_speed=mo.velocity,
        band_end=np.minimum(p.length, case.bore.length - mo.displacement),
        p_top=p_cyl,
        p_bottom=p_s,
        axial_force=gas - p.mass * mo.acceleration,
        tan_beta=mo.tan_beta,
    )


class Film:
    """The film of one step: the positions ``e_top``, ``e_bottom`` (m, ``+x``) held, the
    band ``[0, z1]`` (m below the crown) on the node grid, the gap ``C − e(z) cos θ``."""

    def __init__(self, case: Case, e_top: float, e_bottom: float, z1: float) -> None:
        p = case.piston
        self.n_theta, self.n_z = case.numerics.n_theta, case.numerics.n_z
        self.r, self.c, self.mu, self.length = p.radius, p.clearance, case.viscosity, p.length
        self.pin_z = p.pin_z
        self.e_top, self.e_bottom, self.z1 = e_top, e_bottom, z1
        self.dth = 2.0 * math.pi / self.n_theta
        self.dz = z1 / (self.n_z - 1)
        theta = self.dth * np.arange(self.n_theta)
        self.cos = np.cos(theta)[:, None]
        self.z = self.dz * np.arange(self.n_z)
        self.wz = np.full(self.n_z, self.dz)  # trapezoid weights in z
        self.wz[[0, -1]] = 0.5 * self.dz
        z_face = self.z[:-1] + 0.5 * self.dz
        e_face = e_top + (e_bottom - e_top) * z_face / self.length
        self.h_face = self.c - self.cos * e_face[None, :]

    def pressure(
        self, de_top: float, de_bottom: float, sliding_speed: float, p_top: float, p_bottom: float
    ) -> Array:
        """The reference field ``(n_theta, n_z)`` (Pa; absolute when the end pressures
        are) for these sources: the end rates ``de_top``, ``de_bottom`` (m/s, ``+x``), the
        sliding speed (m/s, ``+z``) and the end pressures ``p_top`` at ``z = 0``,
        ``p_bottom`` at ``z1`` (Pa)."""
        inputs = {
            "radius": self.r,
            "clearance": self.c,
            "viscosity": self.mu,
            "piston_length": self.length,
            "band_end": self.z1,
            "e_top": self.e_top,
            "e_bottom": self.e_bottom,
            "de_top": de_top,
            "de_bottom": de_bottom,
            "sliding_speed": sliding_speed,
            "p_top": p_top,
            "p_bottom": p_bottom,
        }
        return reference_pressure(self.n_theta, self.n_z, inputs)

    def loads(self, p: Array, sliding_speed: float) -> Array:
        """``[F_h, M_h, F_f, M_f]`` of the field ``p`` (N, N·m, N, N·m); affine in ``p``
        (the Couette shear ``−μU/h`` does not depend on it)."""
        ring = self.r * self.dth
        lateral = -(p * self.cos) * ring
        f_h = float(np.sum(lateral * self.wz[None, :]))
        m_h = float(np.sum(lateral * (self.wz * (self.z - self.pin_z))[None, :]))
        dpdz = np.diff(p, axis=1) / self.dz
        tau = -0.5 * self.h_face * dpdz - self.mu * sliding_speed / self.h_face
        area = ring * self.dz
        f_f = float(np.sum(tau) * area)
        m_f = float(-np.sum(tau * self.cos) * self.r * area)
        return np.array([f_h, m_h, f_f, m_f])


def gas_line(film: Film, p_top: float, p_bottom: float) -> Array:
    """Gümbel's threshold ``p_g(z)`` on the nodes (Pa), ``(1, n_z)``."""
    return (p_top + (p_bottom - p_top) * film.z / film.z1)[None, :]


class Stepper:
    """The piston of ``case`` stepped as the module docstring says (no contact model)."""

    def __init__(self, case: Case) -> None:
        if case.numerics.cavitation not in ("none", "gumbel"):
            raise ValueError(f"cavitation {case.numerics.cavitation!r}: none or gumbel only")
        if case.profile() is not None or case.skirt.ovality != 0.0:
            raise ValueError("the straight, round skirt only")
        self.case = case
        self.gumbel = case.numerics.cavitation == "gumbel"
        self.friction_in_rod = case.crank.friction_in_rod_force
        p = case.piston
        self.m, self.length = p.mass, p.length
        arm = p.cg - p.pin_z
        inertia_cg = p.inertia - p.mass * arm**2
        # (v_t, v_b) → (ẋ_g, α̇), and the inertia of (ẍ_g, α̈) in the two equations.
        self.kin = np.array([[1.0 - p.cg / p.length, p.cg / p.length], [-1.0, 1.0]])
        self.kin[1] /= p.length
        self.inertia = np.array([[p.mass, 0.0], [p.mass * arm, inertia_cg]]) @ self.kin

    def step(self, state: Array, d: Drive, k: int) -> tuple[Array, dict[str, float]]:
        """Step ``k`` of the drive from ``state``; the new state and the step's record."""
        e, v = state[:2], state[2:]
        u, z1, p_top = float(d.sliding_speed[k]), float(d.band_end[k]), float(d.p_top[k])
        tan_beta, axial = float(d.tan_beta[k]), float(d.axial_force[k])
        film = Film(self.case, float(e[0]), float(e[1]), z1)
        base = film.pressure(0.0, 0.0, u, p_top, d.p_bottom)
        unit = [film.pressure(1.0, 0.0, 0.0, 0.0, 0.0), film.pressure(0.0, 1.0, 0.0, 0.0, 0.0)]
        gas = gas_line(film, p_top, d.p_bottom)
        # The right-hand sides [T_x + F_h, M_h + M_f] from the loads [F_h, M_h, F_f, M_f].
        rod = -tan_beta if self.friction_in_rod else 0.0
        to_rhs = np.array([[1.0, 0.0, rod, 0.0], [0.0, 1.0, 0.0, 1.0]])
        driving = np.array([-axial * tan_beta, 0.0])

        def solve(free: npt.NDArray[np.bool_]) -> Array:
            """The new velocities with the nodes ``free`` unclamped, the rest at ``p_g``."""
            held = np.where(free, base, gas)
            l0 = film.loads(held, u)
            cols = [film.loads(np.where(free, f, 0.0), 0.0) for f in unit]
            a = self.inertia / d.dt - to_rhs @ np.column_stack(cols)
            b = self.inertia @ v / d.dt + to_rhs @ l0 + driving
            return np.asarray(np.linalg.solve(a, b))

        def free_nodes(vel: Array) -> npt.NDArray[np.bool_]:
            p = base + vel[0] * unit[0] + vel[1] * unit[1]
            return np.asarray(p >= gas) if self.gumbel else np.ones_like(p, dtype=bool)

        free = free_nodes(v)
        seen: list[npt.NDArray[np.bool_]] = []
        for _ in range(100):
            v_new = solve(free)
            now = free_nodes(v_new)
            if np.array_equal(now, free):
                break
            if any(np.array_equal(now, s) for s in seen):
                raise RuntimeError(f"step {k}: the clamp sets cycle")
            seen.append(free)
            free = now
        else:
            raise RuntimeError(f"step {k}: the clamp set did not settle")
        p_new = base + v_new[0] * unit[0] + v_new[1] * unit[1]
        loads = film.loads(np.where(free, p_new, gas), u)
        e_new = e + v_new * d.dt
        e_end = e_new[0] + (e_new[1] - e_new[0]) * z1 / self.length
        record = {
            "e_top": float(e_new[0]),
            "e_bottom": float(e_new[1]),
            "v_top": float(v_new[0]),
            "v_bottom": float(v_new[1]),
            "force": float(loads[0]),
            "moment": float(loads[1]),
            "friction_force": float(loads[2]),
            "friction_moment": float(loads[3]),
            "side_force": -(axial + (loads[2] if self.friction_in_rod else 0.0)) * tan_beta,
            "min_film": film.c - max(abs(float(e_new[0])), abs(float(e_end))),
            "clamped_fraction": float(1.0 - np.mean(free)),
        }
        return np.concatenate([e_new, v_new]), record


def cycle(case: Case, start: tuple[float, float, float, float]) -> dict[str, Array]:
    """One crank revolution of :class:`Stepper` from ``start``; the series of
    :data:`SERIES`, one value per step."""
    d = drive(case)
    st = Stepper(case)
    state = np.asarray(start, dtype=np.float64)
    rows: dict[str, list[float]] = {name: [] for name in SERIES}
    for k in range(len(d.phi)):
        state, rec = st.step(state, d, k)
        for name in SERIES:
            rows[name].append(rec[name])
    return {name: np.asarray(vals) for name, vals in rows.items()}


def main() -> None:
    """Step the jobs of standard input; write their series as an ``.npz`` to stdout."""
    jobs = json.load(sys.stdin)
    out: dict[str, Array] = {}
    for i, job in enumerate(jobs):
        series = cycle(Case.from_dict(job["case"]), tuple(job["start"]))
        out.update({f"{i}/{name}": values for name, values in series.items()})
    buf = io.BytesIO()
    np.savez(buf, **out)  # type: ignore[arg-type]
    sys.stdout.buffer.write(buf.getvalue())


if __name__ == "__main__":
    main()
