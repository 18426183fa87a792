"""The mass-conserving film's oil balance on profiled skirts whose band end moves: the
remap of the content onto the new band (the skirt leaving and re-entering the bore) makes
and loses no oil when the gap is not linear over a cell (a crown relief's kink, a barrel's
chords). A conservation law, independent of the film's solution: the oil in the band changes
by what crosses its two ends, at every step, and over a settled (periodic) cycle the crown's
mean inflow equals the lower end's mean leakage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pistondyn import Case, simulate

JFO = Case.from_toml(Path(__file__).resolve().parents[1] / "examples" / "baseline_jfo.toml")
COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.verdict_check": "off"}


def barrel(height: float) -> list[tuple[float, float]]:
    """A barrel of `height` (m) cresting at 13.75 mm, in 40 chords (m, m)."""
    length, crest = JFO.piston.length, 13.75e-3
    reach = max(crest, length - crest)
    z = np.linspace(0.0, length, 41)
    return [(float(x), float(height * ((x - crest) / reach) ** 2)) for x in z]


@pytest.mark.parametrize(
    "profile",
    [
        {"skirt.crown_relief_depth": 1e-6, "skirt.crown_relief_length": 3e-3},
        {"skirt.profile_table": barrel(1e-6)},
    ],
    ids=["relief 1 µm × 3 mm", "barrel 1 µm"],
)
def test_the_oil_balance_closes_on_a_profiled_skirt(profile: dict[str, object]) -> None:
    r = simulate(JFO.replace({**COARSE, **profile}))
    assert r.status == "ok"
    assert np.ptp(r.band_end) > 5e-3  # the band end moves: the content is remapped
    # Per step, ΔV/Δt − inflow + leakage over the flows' amplitude. Achieved 1.3e-13 and
    # 1.1e-13 (before the remap shared each cell's oil by the exact gap integral: 4.6e-2
    # and 2.9e-2); tolerance 1e-12 (8×).
    assert r.summary.mass_residual_ratio < 1e-12
    # The settled cycle's means: inflow 4.879 = leakage 4.879 cm³/h for the relief (before:
    # −0.214 against 5.610). Achieved 7e-14 (relief) and 3.5e-6 (barrel) of the leakage: the
    # settled content's periodicity, at the settling tolerance; tolerance 1e-5 (3×).
    s = r.summary
    assert s.oil_inflow == pytest.approx(s.oil_leakage, rel=1e-5, abs=0.0)
    assert s.oil_leakage > 0
