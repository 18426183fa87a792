"""The verdict check (``numerics.verdict_check``): a verdict that changes on the next coarser
grid is reported as ``grid_dependent``, not as a result."""

from __future__ import annotations

import dataclasses
import importlib
import warnings
from pathlib import Path

import pytest

from pistondyn import Case, PistondynWarning, PlausibilityWarning, Result, cli, simulate, units
from pistondyn.errors import GridDependenceWarning
from pistondyn.result import VERDICT_TOLERANCE, compare_verdicts
from pistondyn.simulate import coarser_grid

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _quiet(case: Case) -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistondynWarning)
        return simulate(case)


@pytest.fixture(scope="module")
def jfo() -> Result:
    # The mass-conserving baseline at 24×8 settles with a 0.071 µm film; on 16×5 it
    # settles with 0.122 µm (Gaussian asperities; on finer grids it drifts,
    # docs/validation.md).
    case = Case.from_toml(EXAMPLES / "baseline_jfo.toml").replace(COARSE)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        r = simulate(case)
    # One GridDependenceWarning (a NotSettledWarning, which the CLI reports as the status);
    # the thin film's PlausibilityWarnings besides.
    kinds = [w.category for w in got]
    assert kinds.count(GridDependenceWarning) == 1
    assert set(kinds) <= {GridDependenceWarning, PlausibilityWarning}
    return r


@pytest.fixture(scope="module")
def baseline() -> Result:
    return simulate(Case().replace({**COARSE, "numerics.verdict_check": "off"}))


def test_the_coarser_grid() -> None:
    assert coarser_grid(48, 16) == (32, 11)
    assert coarser_grid(72, 24) == (48, 16)
    assert coarser_grid(24, 8) == (16, 5)
    assert coarser_grid(16, 4) == (12, 4)  # the floor
    assert coarser_grid(12, 4) is None and coarser_grid(8, 4) is None


def test_a_verdict_that_moves_with_the_grid_is_grid_dependent(jfo: Result) -> None:
    assert jfo.converged and jfo.status == "grid_dependent"
    check = jfo.grid_check
    assert check is not None and (check.n_theta, check.n_z) == (16, 5)
    # The coarser grid's verdict, settled here independently of the check.
    coarse = _quiet(
        jfo.case.replace(
            {"numerics.n_theta": 16, "numerics.n_z": 5, "numerics.verdict_check": "off"}
        )
    )
    assert check.status == coarse.status == "ok"
    assert check.min_film == coarse.summary.min_film
    assert check.friction_power == coarse.summary.friction_power
    # The rule: the minimum films are 47 % apart (> 25 %) and 0.17 σ (> 0.1 σ); the friction
    # power and the leakage agree within 3 % and 4 %.
    a, b = jfo.summary.min_film, coarse.summary.min_film
    assert abs(a - b) / max(a, b) > VERDICT_TOLERANCE
    assert abs(a - b) > 0.1 * jfo.case.contact.roughness
    assert not check.agrees and len(check.differences) == 1
    assert "minimum film" in check.differences[0]
    # Both verdicts and their figures, in the message and the summary.
    for text in (jfo.message, jfo.summary.grid_check):
        assert "16×5" in text and "24×8" in text
        assert units.MIN_FILM.format(a) in text and units.MIN_FILM.format(b) in text
    assert jfo.message.startswith("GRID-DEPENDENT")
    assert repr(jfo).startswith("<Result GRID-DEPENDENT")


def test_the_check_is_saved_and_shown(jfo: Result, tmp_path: Path) -> None:
    jfo.save(tmp_path / "r.npz")
    back = Result.load(tmp_path / "r.npz")
    assert back == jfo and back.status == "grid_dependent"
    assert back.grid_check == jfo.grid_check
    rows = {a: b for a, b, _ in cli.summary_rows(jfo)}
    assert "GRID-DEPENDENT" in rows["settled"]
    assert rows["coarser-grid check"] == jfo.summary.grid_check
    data = cli.summary_dict(jfo)
    assert data["status"] == "grid_dependent"
    assert data["grid_check"]["status"] == "ok" and data["grid_check"]["n_z"] == 5


def test_a_flipped_status_is_grid_dependent(baseline: Result) -> None:
    # A synthetic pair: the same figures, one settled and one drifting.
    drifting = dataclasses.replace(baseline, converged=False, drifting=True)
    check = compare_verdicts(baseline, drifting, 16, 5)
    assert not check.agrees and check.status == "drifting"
    assert check.differences == ("status drifting there, ok here",)
    assert dataclasses.replace(baseline, grid_check=check).status == "grid_dependent"
    back = compare_verdicts(drifting, baseline, 16, 5)
    assert not back.agrees
    assert dataclasses.replace(drifting, grid_check=back).status == "grid_dependent"
    # A coarser grid that fails is another verdict too.
    failed = compare_verdicts(baseline, None, 16, 5, "ContactError: at the wall")
    assert not failed.agrees and failed.status == "failed"
    assert "ContactError" in failed.figures()


def test_figures_beyond_the_tolerance_differ(baseline: Result) -> None:
    def scaled(f: float) -> Result:
        return dataclasses.replace(baseline, friction_power=baseline.friction_power * f)

    assert compare_verdicts(baseline, scaled(1.0 / (1 - 0.24)), 16, 5).agrees
    check = compare_verdicts(baseline, scaled(1.0 / (1 - 0.26)), 16, 5)
    assert not check.agrees and "friction power" in check.differences[0]


def test_a_grid_converged_verdict_stays_ok(baseline: Result) -> None:
    # The Gümbel baseline out of contact is not checked by default; asked to, its 16×5
    # verdict agrees (friction power 8.009 against 7.979 W).
    assert baseline.grid_check is None
    auto = simulate(Case().replace(COARSE))
    assert auto.grid_check is None and auto.summary.grid_check == ""
    always = simulate(Case().replace({**COARSE, "numerics.verdict_check": "always"}))
    assert always.status == "ok" and always.grid_check is not None
    assert always.grid_check.agrees and "agrees" in always.summary.grid_check
    assert always.message == baseline.message


def test_off_turns_the_check_off() -> None:
    case = Case.from_toml(EXAMPLES / "baseline_jfo.toml").replace(
        {"numerics.n_theta": 16, "numerics.n_z": 5, "numerics.verdict_check": "off"}
    )
    r = _quiet(case)
    assert r.grid_check is None and r.status == "ok"
    with pytest.raises(ValueError, match="verdict_check"):
        case.replace({"numerics.verdict_check": "sometimes"})


def test_a_sweep_records_the_status(jfo: Result) -> None:
    sweep_module = importlib.import_module("pistondyn.sweep")

    rec = sweep_module._record(jfo.case, {}, jfo.status, jfo)
    assert rec["status"] == "grid_dependent" in sweep_module.STATUSES
    assert rec["error"] == jfo.message
    assert "GRID-DEPENDENT" in cli._record_text(rec)


def test_the_cli_prints_the_grid_check_without_breaking_its_columns(
    jfo: Result, capsys: pytest.CaptureFixture[str]
) -> None:
    cli.print_summary(jfo)
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("GRID-DEPENDENT verdict")
    assert any(line.split()[:2] == ["coarser-grid", "check"] for line in out)
    # The figures still end in one column (a long sentence does not push them right).
    power = next(line for line in out if line.strip().startswith("friction power "))
    film = next(line for line in out if line.strip().startswith("minimum film "))
    assert power.index(" W") == film.index(" µm")  # right-aligned numbers
    assert len(power) < 80


def test_pistondyn_run_exits_1_on_a_grid_dependent_verdict(
    jfo: Result, baseline: Result, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    # The run's own simulation is replaced by the fixtures (a real grid-dependent result
    # and a settled one), so only the exit status is under test.
    for result, code in ((jfo, 1), (baseline, 0)):
        monkeypatch.setattr(cli, "simulate", lambda case, progress=None, r=result: r)
        assert cli.main(["run", "--quiet", "--out", str(tmp_path / str(code))]) == code
