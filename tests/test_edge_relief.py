"""The skirt's edge reliefs (skirt.crown_relief_*, skirt.bottom_relief_*): the profile they
give, written out here, and the same film as the equivalent measured profile table."""

from __future__ import annotations

import numpy as np
import pytest

from pistondyn import Case, CaseError, simulate

L = Case().piston.length
COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def test_a_crown_relief_is_a_linear_ramp_from_the_crown_edge() -> None:
    case = Case().replace({"skirt.crown_relief_depth": 2e-6, "skirt.crown_relief_length": 1e-3})
    assert case.profile() == [(0.0, 2e-6), (1e-3, 0.0), (L, 0.0)]
    z = np.array([0.0, 0.25e-3, 0.5e-3, 1e-3, 5e-3, L])
    expected = np.where(z < 1e-3, 2e-6 * (1 - z / 1e-3), 0.0)
    np.testing.assert_allclose(case.deviation(z), expected, rtol=0, atol=1e-21)


def test_the_reliefs_add_to_the_barrel_and_the_taper() -> None:
    changes = {
        "skirt.barrel_height": 1e-6,
        "skirt.taper_crown": 0.5e-6,
        "skirt.crown_relief_depth": 2e-6,
        "skirt.crown_relief_length": 1.5e-3,
        "skirt.bottom_relief_depth": 1e-6,
        "skirt.bottom_relief_length": 2e-3,
    }
    case = Case().replace(changes)
    z = np.linspace(0.0, L, 1001)
    crest, reach = L / 2, L / 2
    barrel = 1e-6 * ((z - crest) / reach) ** 2
    taper = 0.5e-6 * (1 - z / L)
    top = 2e-6 * np.clip(1 - z / 1.5e-3, 0, None)
    bottom = 1e-6 * np.clip((z - (L - 2e-3)) / 2e-3, 0, None)
    # The barrel is tabulated in chords (BARREL_SEGMENTS = 256): its sag between nodes,
    # h (L/256)²/(2 reach²)·... is below 1e-10 m; the ramps are exact.
    np.testing.assert_allclose(case.deviation(z), barrel + taper + top + bottom, atol=1e-10)
    for zz in (0.0, 1.5e-3, L - 2e-3, L):
        assert any(abs(zk - zz) < 1e-15 for zk, _ in case.profile() or [])


# Gümbel's rule discards oil at the relief's cavity: the plausibility warning says so.
@pytest.mark.filterwarnings("ignore::pistondyn.PlausibilityWarning")
def test_a_relief_gives_the_film_of_the_same_measured_profile() -> None:
    relief = Case().replace(
        {**COARSE, "skirt.crown_relief_depth": 2e-6, "skirt.crown_relief_length": 1e-3}
    )
    table = Case().replace({**COARSE, "skirt.profile_table": [[0.0, 2e-6], [1e-3, 0.0], [L, 0.0]]})
    a, b = simulate(relief), simulate(table)
    assert a.summary.friction_power == b.summary.friction_power
    assert np.array_equal(a.e_top, b.e_top)
    assert a.summary.friction_power != simulate(Case().replace(COARSE)).summary.friction_power


def test_bad_reliefs() -> None:
    for changes, field in [
        ({"skirt.crown_relief_depth": -1e-6}, "skirt.crown_relief_depth"),
        ({"skirt.crown_relief_length": 0.0}, "skirt.crown_relief_length"),
        (
            {"skirt.crown_relief_depth": 1e-6, "skirt.crown_relief_length": 0.03},
            "skirt.crown_relief_length",
        ),
        (
            {
                "skirt.crown_relief_depth": 1e-6,
                "skirt.crown_relief_length": 0.012,
                "skirt.bottom_relief_depth": 1e-6,
                "skirt.bottom_relief_length": 0.012,
            },
            "skirt.bottom_relief_length",
        ),
        (
            {
                "skirt.crown_relief_depth": 1e-6,
                "skirt.profile_table": [[0.0, 0.0], [L, 1e-6]],
            },
            "skirt.crown_relief_depth",
        ),
    ]:
        with pytest.raises(CaseError) as info:
            Case().replace(changes)
        assert info.value.field == field, changes
