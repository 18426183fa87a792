"""Case files: exact TOML round trip and clear messages for bad files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pistondyn import Case, CaseError


def test_toml_round_trip_is_exact(tmp_path: Path) -> None:
    case = Case().replace(
        {
            "oil.viscosity": 7.123456789012345e-3,
            "piston.clearance": 3e-6,
            "piston.cg_z": 10.5e-3,
            "numerics.cavitation": "reynolds",
            "operating.pressure_table": ((0.0, 1.4698e6), (math.pi, 1.148e5), (5.0, 3e5)),
        }
    )
    path = tmp_path / "case.toml"
    text = case.to_toml(path)
    assert "# radial clearance C (m)" in text
    assert Case.from_toml(path) == case
    assert Case.from_toml(path).to_toml() == text


def test_default_case_round_trips(tmp_path: Path) -> None:
    path = tmp_path / "base.toml"
    Case().to_toml(path)
    assert Case.from_toml(path) == Case()


@pytest.mark.parametrize(
    ("body", "field", "rule"),
    [
        ("[oil]\nviscosity = -1.0\n", "oil.viscosity", "must be > 0"),
        ("[oil]\nviscosity = 'thick'\n", "oil.viscosity", "must be a number"),
        ("[oil]\ncolour = 'amber'\n", "oil.colour", "unknown field"),
        ("[gearbox]\nratio = 2\n", "gearbox", "unknown section"),
        ("oil = 3\n", "oil", "must be a table"),
        ("[numerics]\nn_theta = 48.0\n", "numerics.n_theta", "must be an integer"),
        ("[numerics]\nn_z = 2\n", "numerics.n_z", "must be in"),
        ("[crank]\nrod_length = 0.005\n", "crank.rod_length", "must exceed"),
        ("[piston]\nclearance = nan\n", "piston.clearance", "must be finite"),
        ("[operating]\nspeed = inf\n", "operating.speed", "must be finite"),
        (
            "[operating]\npressure_table = [[0.0, 1e5]]\n",
            "operating.pressure_table",
            "at least two",
        ),
        ("[numerics]\nsettle = 'fast'\n", "numerics.settle", "must be one of"),
        ("[bore]\nlength = 0.01\n", "bore.length", "holds the piston"),
    ],
)
def test_bad_files_name_file_field_value_rule(
    tmp_path: Path, body: str, field: str, rule: str
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(CaseError, match=rule) as info:
        Case.from_toml(path)
    assert info.value.field == f"{path}: {field}"


def test_malformed_and_missing_files(tmp_path: Path) -> None:
    bad = tmp_path / "broken.toml"
    bad.write_text("[oil\nviscosity = 1\n")
    with pytest.raises(CaseError, match="malformed TOML") as info:
        Case.from_toml(bad)
    assert str(bad) in str(info.value)
    with pytest.raises(CaseError, match="cannot read the case file"):
        Case.from_toml(tmp_path / "missing.toml")


def test_numpy_and_int_values_are_stored_as_plain_numbers(tmp_path: Path) -> None:
    import numpy as np

    a = Case().replace({"oil.viscosity": np.float64(7e-3), "operating.speed": 60})
    b = Case().replace({"oil.viscosity": 7e-3, "operating.speed": 60.0})
    assert a == b and a.to_toml() == b.to_toml()
    assert type(a.oil.viscosity) is float and type(a.operating.speed) is float
    a.to_toml(tmp_path / "np.toml")
    assert Case.from_toml(tmp_path / "np.toml") == b
    assert Case().replace({"numerics.n_z": np.int64(12)}).numerics.n_z == 12


def test_non_utf8_file_is_a_case_error(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes("# 20 \xb0C\n[oil]\nviscosity = 5e-3\n".encode("latin-1"))
    with pytest.raises(CaseError, match="not UTF-8"):
        Case.from_toml(path)
