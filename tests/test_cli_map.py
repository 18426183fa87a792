"""``pistondyn map`` (issue 19, item 5): a refrigerant case over evaporating × condensing
temperatures from the command line, its table and figure; bad input exits 2."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pistondyn import Case, cli
from pistondyn.refrigerant import saturation_pressure

# A coarse film and few crank steps: about 0.25 s a point.
COARSE = {
    "numerics.n_theta": 16,
    "numerics.n_z": 5,
    "numerics.steps_per_cycle": 72,
    "numerics.max_cycles": 60,
}
LBP = {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}
EVAPORATING = (-30.0, -10.0)
CONDENSING = (-20.0, 45.0, 54.4)


def pistondyn(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pistondyn", *args], capture_output=True, text=True
    )


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", head[16:24])
    return w, h


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("map")
    out = {"lbp": d / "lbp.toml", "plain": d / "plain.toml"}
    Case().replace({**LBP, **COARSE}).to_toml(out["lbp"])
    Case().replace(COARSE).to_toml(out["plain"])
    return out


def test_map_writes_the_table_and_the_figure(files: dict[str, Path], tmp_path: Path) -> None:
    out = tmp_path / "map"
    res = pistondyn(
        "map",
        str(files["lbp"]),
        "--evaporating=" + ",".join(map(str, EVAPORATING)),
        "--condensing=" + ",".join(map(str, CONDENSING)),
        "--jobs",
        "1",
        "--out",
        str(out),
    )
    assert res.returncode == 0, res.stderr
    table = pd.read_csv(out / "envelope.csv")
    points = list(
        zip(
            table["operating.evaporating_temperature"],
            table["operating.condensing_temperature"],
            strict=True,
        )
    )
    # (−10, −20) is not run: a point needs its condensing above its evaporating temperature.
    expected = [(e, c) for e in EVAPORATING for c in CONDENSING if c > e]
    assert points == expected
    assert list(table["status"]) == ["ok"] * len(expected)
    # Each point's pressures are CoolProp's saturation pressures at its temperatures,
    # computed here afresh; the CSV's shortest round-trip text keeps every bit.
    for (e, c), ps, pd_ in zip(
        points, table["suction_pressure_Pa"], table["discharge_pressure_Pa"], strict=True
    ):
        assert ps == saturation_pressure("R134a", e)
        assert pd_ == saturation_pressure("R134a", c)
    # R134a at −23.3 °C is the paper's 114.8 kPa; here −30 °C is below it, −10 °C above.
    assert table["suction_pressure_Pa"].iloc[0] < 114.8e3 < table["suction_pressure_Pa"].iloc[-1]
    w, h = png_size(out / "envelope.png")
    assert w > 500 and h > 200
    # The printed table names every point run.
    assert res.stdout.count(" ok ") == len(expected)
    # The sweep's own records are kept beside it (a rerun resumes): one per point.
    assert len(list((out / "cases").glob("*.json"))) == len(expected)


# The refusals in this process (cli.main, exit status and message as the command's).
def test_a_case_without_a_refrigerant_says_what_to_add(
    files: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["map", str(files["plain"]), "--evaporating=-30", "--condensing=45"]
    assert cli.main([*argv, "--out", str(tmp_path / "m")]) == 2
    err = capsys.readouterr().err
    assert "operating.refrigerant" in err and 'refrigerant = "R134a"' in err
    assert not (tmp_path / "m").exists()  # refused before any folder is made


@pytest.mark.parametrize(
    ("evaporating", "condensing", "says"),
    [
        ("-30,x", "45", "'x' is not a temperature"),
        ("-30,,-10", "45", "separated by commas"),
        ("", "45", "separated by commas"),
        ("-30,nan", "45", "finite"),
        ("-30,-30", "45", "given twice"),
        ("10", "0", "no temperature above an evaporating one"),
        ("-200", "45", "operating.evaporating_temperature"),  # off R134a's saturation line
    ],
)
def test_bad_lists_exit_2(
    files: dict[str, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    evaporating: str,
    condensing: str,
    says: str,
) -> None:
    argv = ["map", str(files["lbp"]), f"--evaporating={evaporating}"]
    argv += [f"--condensing={condensing}", "--jobs", "1", "--out", str(tmp_path / "m")]
    assert cli.main(argv) == 2
    assert says in capsys.readouterr().err
