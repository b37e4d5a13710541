"""The Feix taxonomy table and the household-name mapping."""

import pytest

from dexfactory.errors import UnknownNameError
from dexfactory.taxonomy import GRASP_TYPES, HOUSEHOLD_NAMES, grasp_type, parse_types


def test_thirty_three_unique_types_in_three_categories():
    assert [t.id for t in GRASP_TYPES] == list(range(1, 34))
    assert len({t.name for t in GRASP_TYPES}) == 33
    counts = {c: sum(t.category == c for t in GRASP_TYPES) for c in ("power", "intermediate", "precision")}
    assert all(v > 0 for v in counts.values()) and sum(counts.values()) == 33
    assert {t.opposition for t in GRASP_TYPES} == {"palm", "pad", "side"}


def test_lookup_by_id_name_slug_and_household_name():
    assert grasp_type(3).name == "Medium Wrap"
    assert grasp_type("24").name == "Tip Pinch"
    assert grasp_type("power sphere").id == 11
    assert grasp_type("03_medium_wrap").id == 3
    assert grasp_type("lateral pinch").id == 16
    assert grasp_type("hook").id == 15


def test_household_names_cover_the_seed_and_flag_platform():
    seed = {"medium wrap", "lateral pinch", "tip pinch", "tripod", "palmar", "spherical", "cylindrical", "hook", "platform", "index finger extension"}
    assert seed <= set(HOUSEHOLD_NAMES)
    assert HOUSEHOLD_NAMES["platform"] is None
    with pytest.raises(UnknownNameError, match="no Feix id"):
        grasp_type("platform")


def test_unknown_and_selections():
    with pytest.raises(UnknownNameError):
        grasp_type(34)
    with pytest.raises(UnknownNameError, match="unknown grasp type"):
        grasp_type("banana grip")
    assert len(parse_types("all")) == 33
    assert all(t.category == "precision" for t in parse_types("precision"))
    assert [t.id for t in parse_types("3,24,tripod")] == [3, 24, 14]
