"""The engineer's tool end to end: CLI runs, sweeps (resume, Dask), bad files, save/load."""

from __future__ import annotations

import io
import json
import math
import os
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from pistondyn import Case, Result, cli, simulate, units
from pistondyn.settle import CycleReport
from pistondyn.sweep import sweep

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def pistondyn(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pistondyn", *args], capture_output=True, text=True, cwd=cwd
    )


def reject_constant(name: str) -> None:
    raise ValueError(f"not JSON: {name}")


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", head[16:24])
    return w, h


@pytest.fixture(scope="module")
def coarse_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cases") / "coarse.toml"
    Case().replace(COARSE).to_toml(path)
    return path


@pytest.fixture(scope="module")
def coarse_run(
    coarse_file: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[subprocess.CompletedProcess[str], Path]:
    """`pistondyn run` of the coarse case with its progress bar, run once for the tests
    that read its output (they only read it)."""
    out = tmp_path_factory.mktemp("coarse-run") / "out"
    return pistondyn("run", str(coarse_file), "--out", str(out)), out


def test_run_writes_summary_series_and_figures(
    coarse_run: tuple[subprocess.CompletedProcess[str], Path],
) -> None:
    res, out = coarse_run
    assert res.returncode == 0, res.stderr
    assert "friction power" in res.stdout and "cm³/h" in res.stdout and "µm" in res.stdout
    summary = json.loads((out / "summary.json").read_text(), parse_constant=reject_constant)
    assert summary["converged"] is True
    # Every summary figure in its SI and display units, with the factor of the one table.
    for q in units.SUMMARY:
        if q.optional and summary[q.si_key] is None:  # not defined for this model: null
            assert summary[q.key] is None
            continue
        assert summary[q.key] == pytest.approx(summary[q.si_key] * q.factor, rel=1e-15)
    assert summary["oil_leakage_cm3_h"] == pytest.approx(summary["oil_leakage_m3_s"] * 3.6e9)
    assert summary["plausibility"] == []
    # The first cycle has no periodicity error: null, not NaN.
    assert summary["periodicity_history"][0] is None
    df = pd.read_csv(out / "cycle.csv")
    assert len(df) == 360
    for col in ("crank_angle_deg", "side_force_T_x_N", "film_force_F_h_N", "e_pin_m", "min_film_m"):
        assert col in df.columns
    # The series match the summary: mean friction power, minimum film.
    assert df["friction_power_W"].mean() == pytest.approx(summary["friction_power_W"], rel=1e-9)
    assert df["min_film_m"].min() == pytest.approx(summary["min_film_m"], rel=1e-12)
    assert png_size(out / "orbit.png") == (880, 770)
    for name in ("side_force", "moments", "cylinder_pressure"):
        assert png_size(out / f"{name}.png") == (880, 495)
    assert png_size(out / "film_maps.png") == (1650, 462)
    assert Case.from_toml(out / "case.toml") == Case().replace(COARSE)


def test_help_documents_every_command() -> None:
    helps = {}
    for cmd in ([], ["run"], ["sweep"], ["paper"]):
        res = pistondyn(*cmd, "--help")
        assert res.returncode == 0
        assert "--out" in res.stdout or cmd == []
        helps[" ".join(cmd)] = res.stdout
    assert "--vary" in helps["sweep"]
    assert "--dask" in helps["sweep"]


BAD_FILES = {
    "negative viscosity": ("[oil]\nviscosity = -5e-3\n", "oil.viscosity"),
    "zero clearance": ("[piston]\nclearance = 0.0\n", "piston.clearance"),
    "string number": ("[piston]\nmass = 'light'\n", "piston.mass"),
    "boolean number": ("[piston]\nmass = true\n", "piston.mass"),
    "unknown key": ("[piston]\ncolour = 'red'\n", "piston.colour"),
    "unknown section": ("[gearbox]\nratio = 3\n", "gearbox"),
    "nan": ("[crank]\nradius = nan\n", "crank.radius"),
    "infinite": ("[operating]\nspeed = inf\n", "operating.speed"),
    "short rod": ("[crank]\nrod_length = 0.007\n", "crank.rod_length"),
    "pin off piston": ("[piston]\npin_z = 0.05\n", "piston.pin_z"),
    "short bore": ("[bore]\nlength = 0.015\n", "bore.length"),
    "odd grid": ("[numerics]\nn_theta = 47\n", "numerics.n_theta"),
    "float grid": ("[numerics]\nn_z = 16.5\n", "numerics.n_z"),
    "bad model": ("[numerics]\ncavitation = 'elrod'\n", "numerics.cavitation"),
    "suction above discharge": (
        "[operating]\nsuction_pressure = 2e6\n",
        "operating.discharge_pressure",
    ),
    "malformed": ("[oil\nviscosity = 1\n", "malformed TOML"),
    # Outside any physical range (issue 16): the field, the value and the range.
    "huge speed": ("[operating]\nspeed = 1e300\n", "operating.speed = 1e+300: must be <= 1000"),
    "huge mass": ("[piston]\nmass = 1e308\n", "piston.mass = 1e+308: must be <= 1000"),
    "tiny clearance": ("[piston]\nclearance = 1e-300\n", "piston.clearance = 1e-300: must be >="),
    "rough skirt": ("[contact]\nroughness = 1e-3\n", "contact.roughness = 0.001: must be <="),
}


@pytest.mark.parametrize("kind", list(BAD_FILES))
def test_bad_case_file_exits_2_with_a_clear_message(kind: str, tmp_path: Path) -> None:
    body, needle = BAD_FILES[kind]
    path = tmp_path / "bad.toml"
    path.write_text(body)
    res = pistondyn("run", str(path), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    assert str(path) in res.stderr and needle in res.stderr, res.stderr
    assert not (tmp_path / "out").exists()


def test_missing_case_file_exits_2(tmp_path: Path) -> None:
    res = pistondyn("run", str(tmp_path / "nope.toml"))
    assert res.returncode == 2 and "cannot read the case file" in res.stderr
    res = pistondyn("sweep", str(tmp_path / "nope.toml"), "--vary", "oil.viscosity")
    assert res.returncode == 2 and "Traceback" not in res.stderr


def test_result_save_load_round_trip(tmp_path: Path) -> None:
    r = simulate(Case().replace(COARSE))
    r.save(tmp_path / "r.npz")
    back = Result.load(tmp_path / "r.npz")
    assert back == r
    assert back.summary == r.summary
    pd.testing.assert_frame_equal(back.to_dataframe(), r.to_dataframe())


VARY = {"piston.clearance": [3e-6, 4e-6], "oil.viscosity": [5e-3, 7e-3]}


def test_interrupted_sweep_resumes_without_recomputing(tmp_path: Path) -> None:
    base = Case().replace(COARSE)
    full = sweep(base, VARY, jobs=1, out=tmp_path / "full")

    class Stop(KeyboardInterrupt):
        pass

    def stop_after_two(done: int, total: int, rec: dict[str, Any]) -> None:
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        sweep(base, VARY, jobs=1, out=tmp_path / "part", progress=stop_after_two)
    assert len(pd.read_csv(tmp_path / "part" / "sweep.csv")) == 2
    computed: list[dict[str, Any]] = []
    sweep(
        base, VARY, jobs=2, out=tmp_path / "part", progress=lambda d, t, rec: computed.append(rec)
    )
    assert len(computed) == 2  # only the two unfinished cases ran again
    a = (tmp_path / "full" / "sweep.csv").read_text()
    b = (tmp_path / "part" / "sweep.csv").read_text()
    assert a == b
    assert len(full) == 4 and set(full["status"]) == {"ok"}


def test_failed_case_is_recorded_and_others_kept(tmp_path: Path) -> None:
    base = Case().replace(COARSE)
    base = base.replace({"contact.model": "none"})  # no asperities: the thin oil fails
    frame = sweep(base, {"oil.viscosity": [5e-3, 2e-5]}, jobs=1, out=tmp_path)
    assert list(frame["status"]) == ["ok", "failed"]
    assert "ContactError" in frame["error"].iloc[1] and "cycle" in frame["error"].iloc[1]
    assert frame["status"].iloc[1] == "failed"
    assert np.isfinite(frame["friction_power_W"].iloc[0])


def test_dask_sweep_equals_local_processes(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    base = Case().replace(COARSE)
    local = sweep(base, VARY, jobs=2)
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep(base, VARY, client=client, out=tmp_path)
    pd.testing.assert_frame_equal(local, remote)


def test_cli_sweep_and_paper(coarse_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "sw"
    res = pistondyn(
        "sweep",
        str(coarse_file),
        "--vary",
        "piston.clearance=3e-6,4e-6",
        "--jobs",
        "2",
        "--out",
        str(out),
    )
    assert res.returncode == 0, res.stderr
    df = pd.read_csv(out / "sweep.csv")
    assert list(df["piston.clearance"]) == [3e-6, 4e-6]
    assert png_size(out / "pin_orbits.png")[0] > 0 and (out / "trends.png").stat().st_size > 0
    paper = tmp_path / "paper"
    res = pistondyn("paper", "--quick", "--out", str(paper))
    assert res.returncode == 0, res.stderr
    report = (paper / "report.md").read_text()
    assert "## Table 2" in report and "| 5 | 4 | 8.393 |" in report
    assert "pistondyn: error" not in res.stderr
    for fig in (
        "fig2_side_force.png",
        "fig4_orbit.png",
        "clearance_pin_orbits.png",
        "bore_trends.png",
    ):
        assert f"({fig})" in report and (paper / fig).stat().st_size > 10_000


def test_usage_and_environment_errors_exit_2(coarse_file: Path, tmp_path: Path) -> None:
    res = pistondyn("sweep", str(coarse_file), "--vary", "oil.viscosity=5e-3", "--jobs", "0")
    assert res.returncode == 2 and "--jobs 0: must be >= 1" in res.stderr
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    res = pistondyn("run", str(coarse_file), "--out", str(blocker / "out"), "--quiet")
    assert res.returncode == 2 and "Traceback" not in res.stderr


def no_simulation(*args: object, **kwargs: object) -> None:
    raise AssertionError("simulated before checking the output folder")


@pytest.mark.parametrize("command", ["run", "sweep", "paper"])
def test_unwritable_out_is_refused_before_simulating(
    command: str,
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib

    monkeypatch.setattr(cli, "simulate", no_simulation)
    monkeypatch.setattr(importlib.import_module("pistondyn.sweep"), "simulate", no_simulation)
    monkeypatch.setattr(importlib.import_module("pistondyn.paper"), "sweep", no_simulation)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for out in (blocker, blocker / "out"):
        args = {
            "run": ["run", str(coarse_file)],
            "sweep": ["sweep", str(coarse_file), "--vary", "oil.viscosity=5e-3,6e-3"],
            "paper": ["paper", "--quick"],
        }[command]
        assert cli.main([*args, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert f"--out {out}: cannot write there" in err, err


def test_interrupted_run_says_so_without_the_sweeps_message(
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "simulate", interrupted)
    assert cli.main(["run", str(coarse_file), "--out", str(tmp_path), "--quiet"]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "the run did not finish" in err
    assert "finished cases" not in err and "rerun the same command" not in err


def test_quiet_run_prints_no_bar(coarse_file: Path, tmp_path: Path) -> None:
    res = pistondyn("run", str(coarse_file), "--out", str(tmp_path), "--quiet")
    assert res.returncode == 0
    assert res.stderr == ""


def test_progress_shows_the_distance_to_settling_not_a_cycle_total(
    coarse_run: tuple[subprocess.CompletedProcess[str], Path],
) -> None:
    res, _ = coarse_run
    assert res.returncode == 0
    assert "settling" in res.stderr and "distance" in res.stderr
    assert "/400" not in res.stderr  # no total of max_cycles


def test_progress_bar_is_the_log_distance_to_the_tolerance() -> None:
    buf = io.StringIO()
    bar, update = cli.progress_bar(1e-4, file=buf)
    shown = []
    update(CycleReport(1, "plain", math.nan, math.inf))
    shown.append(bar.n)
    for cycle, dist in enumerate([1e-1, 1e-2, 1e-3, 1e-4, 5e-5], start=2):
        update(CycleReport(cycle, "skip", 1e-3, dist))
        shown.append(bar.n)
    bar.close()
    # 0 % before a distance is known; then log-linear: 1e-1 → 1e-4 is 3 decades.
    assert shown == [0, 0, 33, 67, 100, 100]
    text = buf.getvalue()
    assert "cycle 6 (skip)" in text and "distance 5.0e-05 C" in text


def test_film_angle_option_chooses_the_film_maps(
    coarse_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pistondyn import plot

    chosen: list[object] = []
    original = plot.film_maps_figure

    def spy(r: Result, k: int | None = None, angle_deg: float | None = None) -> object:
        chosen.append(angle_deg)
        return original(r, k, angle_deg)

    monkeypatch.setattr(plot, "film_maps_figure", spy)
    out = tmp_path / "out"
    assert (
        cli.main(["run", str(coarse_file), "--out", str(out), "--quiet", "--film-angle", "90"]) == 0
    )
    assert cli.main(["run", str(coarse_file), "--out", str(out), "--quiet"]) == 0
    assert chosen == [90.0, None]


def test_sweep_over_a_text_field(coarse_file: Path, tmp_path: Path) -> None:
    res = pistondyn(
        "sweep",
        str(coarse_file),
        "--vary",
        "numerics.cavitation=gumbel,reynolds",
        "--jobs",
        "1",
        "--out",
        str(tmp_path),
    )
    assert res.returncode == 0, res.stderr
    assert list(pd.read_csv(tmp_path / "sweep.csv")["numerics.cavitation"]) == [
        "gumbel",
        "reynolds",
    ]
    assert (tmp_path / "pin_orbits.png").exists() and not (tmp_path / "trends.png").exists()


# -- hostile command lines (issue 16, §3) --------------------------------------------------


@pytest.mark.parametrize("angle", ["nan", "inf", "-inf", "NaN", "ten"])
def test_film_angle_must_be_a_finite_number(
    angle: str,
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(cli, "simulate", no_simulation)
    with pytest.raises(SystemExit) as info:
        cli.main(["run", str(coarse_file), "--out", str(tmp_path), "--film-angle", angle])
    assert info.value.code == 2
    assert "--film-angle" in capsys.readouterr().err


@pytest.mark.parametrize("body", ["", "# nothing but a comment\n"])
def test_empty_case_file_is_refused_with_the_way_to_the_baseline(
    body: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(cli, "simulate", no_simulation)
    path = tmp_path / "empty.toml"
    path.write_text(body)
    for case in (str(path), os.devnull):
        assert cli.main(["run", case, "--out", str(tmp_path / "out"), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert f"{case}: empty case file; to run the baseline give no file" in err, err


@pytest.mark.parametrize("command", ["run", "sweep", "states"])
def test_empty_out_is_refused(
    command: str,
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib

    monkeypatch.setattr(cli, "simulate", no_simulation)
    monkeypatch.setattr(importlib.import_module("pistondyn.sweep"), "simulate", no_simulation)
    monkeypatch.chdir(tmp_path)  # where an empty --out would write
    args = {
        "run": ["run", str(coarse_file)],
        "sweep": ["sweep", str(coarse_file), "--vary", "oil.viscosity=5e-3,6e-3"],
        "states": ["states", str(coarse_file)],
    }[command]
    for out in ("", "  "):
        assert cli.main([*args, "--out", out]) == 2
        assert "empty folder name" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_one_field_varied_twice_is_an_error(
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib

    monkeypatch.setattr(importlib.import_module("pistondyn.sweep"), "simulate", no_simulation)
    twice = ["--vary", "piston.clearance=3e-6", "--vary", " piston.clearance =4e-6,5e-6"]
    assert cli.main(["sweep", str(coarse_file), *twice, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "piston.clearance is already varied" in err and "3e-6" in err, err
    boxes = ["--vary", "piston.clearance=2e-6:4e-6", "--vary", "piston.clearance=3e-6:6e-6"]
    assert cli.main(["optimize", str(coarse_file), *boxes, "--out", str(tmp_path)]) == 2
    assert "piston.clearance is already varied" in capsys.readouterr().err
    assert not (tmp_path / "sweep.csv").exists() and not (tmp_path / "study.log").exists()


def test_case_file_with_a_byte_order_mark_runs(tmp_path: Path) -> None:
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + Case().replace(COARSE).to_toml().encode("utf-8"))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    assert Case.from_toml(out / "case.toml") == Case().replace(COARSE)


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        (None, "cannot read the case file (No such file or directory)"),
        ("[oil\n", "malformed TOML"),
        (b"\xb0C = 1\n", "not UTF-8"),
    ],
)
def test_file_level_errors_name_the_file_without_a_value(
    body: str | bytes | None, needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "x.toml"
    if isinstance(body, bytes):
        path.write_bytes(body)
    elif body is not None:
        path.write_text(body)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"pistondyn: error: {path}: " in err and needle in err, err
    assert "= None" not in err


def test_too_large_grid_names_the_file_and_the_field(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(cli, "simulate", no_simulation)
    path = tmp_path / "big.toml"
    path.write_text("[numerics]\nn_theta = 4096\nn_z = 4096\n")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    # README: "one message naming the file, the dotted field, the value and the rule".
    assert f"{path}: numerics.n_theta = 4096: " in err, err
    assert "16777216 must be <= 4000000" in err


def test_optimize_refuses_three_objectives(
    coarse_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib

    monkeypatch.setattr(importlib.import_module("pistondyn.sweep"), "simulate", no_simulation)
    objectives = [
        x for o in ("friction_power", "oil_leakage", "max:min_film") for x in ("--objective", o)
    ]
    code = cli.main(
        [
            "optimize",
            str(coarse_file),
            "--vary",
            "piston.clearance=3e-6:5e-6",
            *objectives,
            "--trials",
            "2",
            "--out",
            str(tmp_path / "opt"),
        ]
    )
    assert code == 2
    assert "one objective (the best design) or two (a Pareto front)" in capsys.readouterr().err
    assert not (tmp_path / "opt").exists()
