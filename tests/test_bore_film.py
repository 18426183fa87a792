"""The oil supply at the band's ends (``oil.supply``) and the oil film on the bore
(docs/theory.md, "The oil supply from the bore")."""

from __future__ import annotations

import re

import pytest

from pistondyn import Case, CaseError

JFO = {"numerics.cavitation": "jfo", "numerics.n_theta": 24, "numerics.n_z": 8}


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        # A fraction means something only when the supply is the fractions.
        ({"oil.crown_fraction": 0.9}, "oil.crown_fraction", "needs oil.supply = 'fractions'"),
        (
            {"oil.skirt_fraction": 0.5, "oil.supply": "bore_film"},
            "oil.skirt_fraction",
            "needs oil.supply = 'fractions' (it is 'bore_film')",
        ),
        ({"oil.crankcase_supply": 0.5}, "oil.crankcase_supply", "needs oil.supply = 'bore_film'"),
        (
            {"oil.crankcase_supply": 1.5, "oil.supply": "bore_film"},
            "oil.crankcase_supply",
            "[0.0, 1.0]",
        ),
        ({"oil.supply": "splash"}, "oil.supply", "one of"),
    ],
)
def test_bad_supply_fields_name_field_value_and_rule(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError) as info:
        Case().replace({**JFO, **changes})
    assert info.value.field == field and rule in info.value.rule
    assert str(info.value).startswith(f"{field} = ")


def test_the_bore_film_needs_the_mass_conserving_film() -> None:
    with pytest.raises(
        CaseError, match=re.escape("numerics.cavitation = 'jfo' (it is 'gumbel')")
    ) as info:
        Case().replace({"oil.supply": "bore_film"})
    assert info.value.field == "oil.supply" and info.value.value == "bore_film"


def test_the_supplies_that_are_allowed() -> None:
    assert Case().oil.supply == "flooded" and Case().oil.crankcase_supply == 1.0
    c = Case().replace({**JFO, "oil.supply": "fractions", "oil.crown_fraction": 0.9})
    assert c.oil.crown_fraction == 0.9
    c = Case().replace({**JFO, "oil.supply": "bore_film", "oil.crankcase_supply": 0.2})
    assert c.oil.crankcase_supply == 0.2
