"""The oil on the bore as a result (``oil.supply = "bore_film"``): the result keeps the bore
its cycle started from (``Result.start_bore``, in the result file too) and every replay
starts from it; the bore film over the cycle (``Result.bore_film_history``), its figure
(``plot.bore_film_figure``, ``bore_film.png`` of ``pistondyn run``).

Oracles: the replay against the recorded series of the settling's own cycle (bit for bit,
and a replay from a dry bore — what every replay did before — differs); the history
against an independent kernel run of the whole cycle in one call (its end bore, bit for
bit). Consistency checks (our own definitions): the history's oil against the recorded
``bore_oil`` series, nothing moves under the skirt away from its ends.

Coarse and short (24×8, 180 steps, a few cycles): the cycles need not be settled, only
reproduced.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from pistondyn import Case, CaseError, ContactError, PistondynWarning, Result, cli, plot, simulate
from pistondyn.cycle_map import CaseMap
from pistondyn.replay import replay_film, replay_steps

COARSE = {
    "numerics.n_theta": 24,
    "numerics.n_z": 8,
    "numerics.steps_per_cycle": 180,
    "numerics.cavitation": "jfo",
    "numerics.verdict_check": "off",
}
# The series of the kernel a replay must reproduce (Result keeps them as they come).
REPLAYED = (
    "e_top",
    "e_bottom",
    "min_film",
    "supply_crown",
    "supply_lower",
    "bore_oil",
    "cylinder_oil_flow",
    "crankcase_oil_flow",
    "inflow",
    "leakage",
    "contact_normal_load",
)


def quiet(changes: dict[str, object]) -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistondynWarning)
        return simulate(Case().replace({**COARSE, **changes}))


@pytest.fixture(scope="module")
def bore() -> Result:
    """The default compressor fed from the bore, the last of 4 cycles (not settled)."""
    return quiet({"oil.supply": "bore_film", "numerics.max_cycles": 4})


def test_the_result_keeps_the_bore_its_cycle_started_from(bore: Result) -> None:
    r = bore
    assert r.start_bore is not None
    film, ridge = r.start_bore
    columns = r.case.numerics.n_theta // 2 + 1
    assert film.shape[0] == columns and ridge.shape == (2, columns)
    # Not a dry bore: a replay from a dry one would be another cycle.
    assert float(np.max(film)) > 0.1 * r.case.piston.clearance
    # The recorded oil on the bore after the first step is what the start bore held, give
    # or take one step's exchange (the start bore is the one the recorded cycle used).
    c = r.case.numerics.n_theta
    arc = np.full(columns, 2.0) * r.case.piston.radius * 2.0 * math.pi / c
    arc[[0, -1]] *= 0.5
    dx = r.case.bore.length / film.shape[1]
    held = float(np.sum(film * arc[:, None]) * dx + np.sum(ridge))
    assert r.bore_oil[0] == pytest.approx(held, rel=0.05)  # one step's exchange: ~1 %
    # The other supplies keep none.
    flooded = quiet({"numerics.max_cycles": 2})
    assert flooded.start_bore is None


def test_a_replay_reproduces_the_recorded_cycle_bit_for_bit(bore: Result) -> None:
    r = bore
    # The cycle in one kernel call, independently of the replay module.
    out = CaseMap(r.case).run(r.start_state, content=r.start_content, bore=r.start_bore)  # type: ignore[arg-type]
    for name in REPLAYED:
        assert np.array_equal(out[name], getattr(r, name), equal_nan=True), name
    # Step by step (wear map, bore film history): the same steps.
    shown = (0, 45, 130, r.steps - 1)
    steps: dict[int, dict[str, float]] = {}
    films: dict[int, dict[str, np.ndarray]] = {}
    for k, o, st in replay_steps(r.case, r.start_state, r.start_content, r.start_bore):
        steps[k] = o
        if k in shown:
            film, content = st.last_film(), st.content()
            assert film is not None and content is not None
            films[k] = {**film, "content": content[0]}
    for name in REPLAYED:
        got = np.array([steps[k][name] for k in range(r.steps)])
        assert np.array_equal(got, getattr(r, name), equal_nan=True), name
    # film_at: the film those steps solved, at a few steps.
    for k in shown:
        film = r.film_at(k)
        for name in ("film", "pressure", "content"):
            assert np.array_equal(film[name], films[k][name]), (k, name)
    # What every replay did before the result kept its bore: from a dry bore. Another
    # cycle (measured: min_film off by 1.6 µm, bore_oil by all it held).
    dry = CaseMap(r.case).run(r.start_state, content=r.start_content)  # type: ignore[arg-type]
    assert not np.array_equal(dry["min_film"], r.min_film)
    assert not np.array_equal(dry["bore_oil"], r.bore_oil)
    old = replay_film(r.case, r.start_state, r.start_content, 130)
    assert not np.array_equal(old["film"], r.film_at(130)["film"])


def test_the_result_file_keeps_the_bore(bore: Result, tmp_path: Path) -> None:
    r = bore
    r.save(tmp_path / "r.npz")
    back = Result.load(tmp_path / "r.npz")
    assert back == r and back.start_bore is not None and r.start_bore is not None
    assert np.array_equal(back.start_bore[0], r.start_bore[0])
    assert np.array_equal(back.start_bore[1], r.start_bore[1])
    assert np.array_equal(back.film_at(130)["film"], r.film_at(130)["film"])
    # Equality sees the bore.
    other = dataclasses.replace(r, start_bore=(r.start_bore[0] * 0.5, r.start_bore[1]))
    assert other != r
    # A file of an older pistondyn (no bore arrays) reads as None.
    with np.load(tmp_path / "r.npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if not k.startswith("start_bore")}
    np.savez_compressed(tmp_path / "old.npz", **arrays)
    old = Result.load(tmp_path / "old.npz")
    assert old.start_bore is None and old != r
    # Its replays start from a dry bore, as they did.
    assert not np.any(old.bore_film_history().start_film)


def test_the_wear_map_replays_from_the_start_bore() -> None:
    # A starved crankcase: the skirt reaches the asperities within 4 cycles. The map's
    # integral equals the summary's wear load only when the replay is the recorded cycle.
    r = quiet({"oil.supply": "bore_film", "oil.crankcase_supply": 0.2, "numerics.max_cycles": 4})
    assert r.summary.wear_load > 0.0 and r.start_bore is not None
    # Two sums of the same terms in another order: round-off (achieved 1e-15).
    assert r.wear_map().integral() == pytest.approx(r.summary.wear_load, rel=1e-12)
    # From a dry bore (what the map replayed before, and still does for an older file)
    # the crown is starved and this cycle runs into the wall (at 78°).
    dry = dataclasses.replace(r, start_bore=None)
    with pytest.raises(ContactError):
        dry.wear_map()


def test_the_bore_film_history_over_the_cycle(bore: Result) -> None:
    r = bore
    h = r.bore_film_history()
    n, columns, cells = r.steps, r.case.numerics.n_theta // 2 + 1, len(h.x)
    assert h.film.shape == (n, columns, cells) and h.ridge.shape == (n, 2, columns)
    assert np.array_equal(h.crank_angle, r.crank_angle)
    assert h.theta[0] == 0.0 and h.theta[-1] == pytest.approx(math.pi, rel=1e-15)
    assert h.edges[0] == 0.0 and h.edges[-1] == pytest.approx(r.case.bore.length, rel=1e-15)
    assert np.array_equal(h.thrust, h.film[:, 0]) and np.array_equal(h.anti_thrust, h.film[:, -1])
    assert np.array_equal(h.start_film, r.start_bore[0])  # type: ignore[index]
    # The last step is the end bore of the cycle in one kernel call (bit for bit).
    cmap = CaseMap(r.case)
    cmap.run(r.start_state, content=r.start_content, bore=r.start_bore)  # type: ignore[arg-type]
    end = cmap.bore()
    assert end is not None
    assert np.array_equal(h.film[-1], end[0]) and np.array_equal(h.ridge[-1], end[1])
    # Consistency: the oil on the bore and in the ridges is the recorded bore_oil (the
    # kernel's sum in another order: round-off, achieved 5e-16).
    radius, c = r.case.piston.radius, r.case.numerics.n_theta
    arc = np.full(columns, 2.0 * math.pi * radius / c * 2.0)
    arc[[0, -1]] *= 0.5
    dx = float(h.edges[1] - h.edges[0])
    held = np.einsum("kic,i->k", h.film, arc) * dx + np.sum(h.ridge, axis=(1, 2))
    assert np.max(np.abs(held - r.bore_oil)) <= 1e-13 * float(np.max(r.bore_oil))
    # The kernel's cap keeps both >= 0 (round-off margin on ridges of order C L² R dθ).
    p = r.case.piston
    assert float(np.min(h.film)) >= -1e-12 * p.clearance
    assert float(np.min(h.ridge)) >= -1e-12 * p.clearance * p.length**2
    # Where the skirt covers the bore: the crown at the displacement, the band's end below.
    assert np.array_equal(h.crown, r.displacement)
    assert np.array_equal(h.lower, r.displacement + r.band_end)
    covered = h.covered
    assert covered.any(axis=1).all()  # the skirt always covers a whole cell here
    # Under the skirt, away from its ends, nothing moves: a cell covered after two steps
    # running keeps its film to the bit.
    both = covered[1:] & covered[:-1]
    assert both.sum() > n  # many such cells
    for k, cell in zip(*np.nonzero(both), strict=True):
        assert np.array_equal(h.film[k + 1, :, cell], h.film[k, :, cell])
    # Another supply has no bore film.
    flooded = dataclasses.replace(r, case=r.case.replace({"oil.supply": "flooded"}))
    with pytest.raises(CaseError, match="bore_film") as info:
        flooded.bore_film_history()
    assert info.value.field == "oil.supply"


def test_the_skirt_leaves_no_oil_where_it_swept_a_dry_bore(bore: Result) -> None:
    # From a dry bore at TDC, over the down-stroke: whatever the ends leave on the bore is
    # outside the skirt, and the cells the skirt covers (swept by its lower end, or dry)
    # hold no oil at all.
    r = bore
    covered = r.bore_film_history().covered
    half = r.steps // 2
    for k, _, st in replay_steps(r.case, r.start_state, r.start_content, None):
        if k >= half:
            break
        got = st.bore_film()
        assert got is not None
        film = np.asarray(got["film"])
        assert np.all(film[:, covered[k]] == 0.0), k
        if k > 10:
            assert float(np.max(film)) > 0.0  # the crown has left oil behind it


def test_the_cells_under_the_skirt_are_bare_over_the_whole_cycle(bore: Result) -> None:
    # An end takes a cell's oil where it lies (its part outside the skirt), so every cell
    # the skirt wholly covers holds no oil at any step, up-stroke included (a cell-average
    # pick-up kept e⁻¹ of it: 37 % of the bore's oil sat under the skirt).
    h = bore.bore_film_history()
    for k in range(bore.steps):
        # Round-off of the open-part shares, on films of order C.
        assert (
            float(np.max(np.abs(h.film[k][:, h.covered[k]]))) < 1e-12 * bore.case.piston.clearance
        ), k


def test_the_bore_film_figure(bore: Result) -> None:
    r = bore
    h = r.bore_film_history()
    fig = plot.bore_film_figure(r, h)
    thrust, anti, supply = fig.axes[:3]
    # The maps show the history's film in µm, the thrust side first.
    for ax, film in ((thrust, h.thrust), (anti, h.anti_thrust)):
        mesh = ax.collections[0]
        assert np.allclose(np.asarray(mesh.get_array()).reshape(film.T.shape), film.T * 1e6)
    assert "thrust side" in thrust.get_title() and "anti-thrust" in anti.get_title()
    # The skirt's span outlined: the crown and the band's lower end, in mm.
    crown, lower = (np.asarray(p.get_data().values) for p in thrust.patches)  # type: ignore[attr-defined]
    assert np.array_equal(crown, h.crown * 1e3) and np.array_equal(lower, h.lower * 1e3)
    # The supply fractions as recorded; the oil carried into the cylinder adds up to the
    # cycle's total (mm³).
    assert np.array_equal(supply.lines[0].get_ydata(), r.supply_crown)
    assert np.array_equal(supply.lines[1].get_ydata(), r.supply_lower)
    (twin,) = (ax for ax in fig.axes if ax.get_ylabel().startswith("oil into the cylinder"))
    carried = np.asarray(twin.lines[0].get_ydata())
    assert carried[-1] == pytest.approx(r.summary.oil_to_cylinder * 1e9, rel=1e-12)
    # Another supply has no such figure.
    flooded = dataclasses.replace(r, case=r.case.replace({"oil.supply": "flooded"}))
    with pytest.raises(CaseError):
        plot.bore_film_figure(flooded)


def test_pistondyn_run_writes_the_bore_film_figure(
    bore: Result, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Only this figure (the others are tests/test_cli.py's; rendering them costs seconds).
    monkeypatch.setattr(cli, "FIGURES", {})
    out = tmp_path / "run"
    pngs = cli.write_run(bore, out)
    assert pngs == [out / cli.BORE_FIGURE] and (out / "bore_film.png").stat().st_size > 10_000
    # Without the bore film: none, and the one an earlier run left there goes.
    flooded = quiet({"numerics.max_cycles": 2})
    assert cli.write_run(flooded, out) == [] and not (out / "bore_film.png").exists()
