"""Shared fixtures: the paper's baseline piston (Kim 2003, Table 1) as film inputs."""

from __future__ import annotations

from typing import Any

import pytest

R = 11.5e-3
C = 4e-6
MU = 5e-3
L = 22e-3


def film_inputs(**overrides: float) -> dict[str, float]:
    """Film inputs (SI) of a centred, still baseline piston, with overrides."""
    base = {
        "radius": R,
        "clearance": C,
        "viscosity": MU,
        "piston_length": L,
        "band_end": L,
        "pin_z": 11e-3,
        "e_top": 0.0,
        "e_bottom": 0.0,
        "de_top": 0.0,
        "de_bottom": 0.0,
        "sliding_speed": 0.0,
        "p_top": 1.0e5,
        "p_bottom": 1.0e5,
    }
    base.update(overrides)
    return base


@pytest.fixture
def busy() -> dict[str, float]:
    """A tilted, squeezing, sliding film with a pressure drop: every term active."""
    return film_inputs(
        e_top=0.4 * C,
        e_bottom=-0.3 * C,
        de_top=3e-5,
        de_bottom=-5e-5,
        sliding_speed=-3.0,
        p_top=8e5,
    )


def stepper(case: Any, **kw: object) -> Any:
    """A kernel stepper for ``case``'s piston and oil on the 24×8 grid; ``kw`` are passed on
    as they are and replace those defaults (``cavitation``, ``clearance``, ``n_z``, …)."""
    from pistondyn import _core

    p = case.piston
    args: dict[str, object] = {
        "mass": p.mass,
        "inertia_pin": p.inertia,
        "radius": p.radius,
        "length": p.length,
        "pin_z": p.pin_z,
        "cg_z": p.cg,
        "clearance": p.clearance,
        "viscosity": case.oil.viscosity,
        "n_theta": 24,
        "n_z": 8,
    }
    return _core.Stepper(**{**args, **kw})  # type: ignore[arg-type]
