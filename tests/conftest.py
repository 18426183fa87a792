"""Shared fixtures: the paper's baseline piston (Kim 2003, Table 1) as film inputs."""

from __future__ import annotations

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
