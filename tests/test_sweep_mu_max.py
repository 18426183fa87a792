"""A sweep's records carry each settled case's ``|μ|max`` (``mu_max``), so that a stability
study reads it from the record; a record of an older pistondyn, without it, is recomputed."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from pistondyn import Case, Result
from pistondyn.errors import RecordWarning
from pistondyn.sweep import case_key, sweep

COARSE = {
    "numerics.n_theta": 16,
    "numerics.n_z": 5,
    "numerics.steps_per_cycle": 72,
    "numerics.max_cycles": 60,
}
VARY = {"oil.viscosity": [5e-3, 7e-3]}


def base() -> Case:
    return Case().replace(COARSE)


def record(out: Path, case: Case) -> dict[str, Any]:
    rec: dict[str, Any] = json.loads((out / "cases" / f"{case_key(case)}.json").read_text())
    return rec


def test_each_record_carries_its_largest_multiplier(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    frame = sweep(base(), VARY, jobs=1, out=out)
    assert list(frame["status"]) == ["ok", "ok"]
    csv = pd.read_csv(out / "sweep.csv")
    for k, mu in enumerate(VARY["oil.viscosity"]):
        case = base().replace({"oil.viscosity": mu})
        stored = Result.load(out / "cases" / f"{case_key(case)}.npz")
        # The moduli of the stored multipliers, taken here.
        expected = max(abs(complex(m)) for m in stored.multipliers)
        assert 0.0 < expected < 1.0  # a stable settled orbit
        assert record(out, case)["mu_max"] == expected
        assert frame["mu_max"].iloc[k] == expected
        assert csv["mu_max"].iloc[k] == expected


def test_an_unsettled_case_has_no_mu_max_and_no_nan(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    frame = sweep(base().replace({"numerics.max_cycles": 4}), VARY, jobs=1, out=out)
    assert list(frame["status"]) == ["not_settled", "not_settled"]  # 4 cycles do not settle
    for mu in VARY["oil.viscosity"]:
        case = base().replace({"numerics.max_cycles": 4, "oil.viscosity": mu})
        assert record(out, case)["mu_max"] is None  # JSON null
    assert "nan" not in (out / "sweep.csv").read_text().lower()
    assert pd.read_csv(out / "sweep.csv")["mu_max"].isna().all()  # empty cells


def test_a_record_without_mu_max_is_recomputed(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    sweep(base(), VARY, jobs=1, out=out)
    case = base().replace({"oil.viscosity": 7e-3})
    path = out / "cases" / f"{case_key(case)}.json"
    old = {k: v for k, v in json.loads(path.read_text()).items() if k != "mu_max"}
    path.write_text(json.dumps(old))
    computed: list[dict[str, Any]] = []
    with pytest.warns(RecordWarning, match="no mu_max"):
        frame = sweep(
            base(), VARY, jobs=1, out=out, progress=lambda d, t, rec: computed.append(rec)
        )
    assert [rec["values"] for rec in computed] == [{"oil.viscosity": 7e-3}]
    assert math.isfinite(record(out, case)["mu_max"])
    assert frame["mu_max"].notna().all()
