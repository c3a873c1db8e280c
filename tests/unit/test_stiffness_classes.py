"""Vehicle class table: parse and check, first-match assignment, class statistics."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from pycrash_data.errors import InputError
from pycrash_data.resources import vehicle_classes_csv
from pycrash_data.stiffness.classes import CLASS_COLUMNS, assign_classes, class_statistics, parse_class_rules


@pytest.fixture(scope="module")
def seed_rules():
    with vehicle_classes_csv().open(newline="") as f:
        return parse_class_rules(csv.DictReader(f), source=str(vehicle_classes_csv()))


def test_seed_table_is_valid_and_names_are_stable(seed_rules):
    names = [r.name for r in seed_rules]
    assert len(names) == len(set(names))
    for prefix in ("car-small-", "car-mid-", "car-large-", "suv-", "pickup-", "van-"):
        assert any(n.startswith(prefix) for n in names), prefix


def test_assignment_of_the_seed_table(seed_rules):
    # Source: the seed table (pycrash_data/data/vehicle_classes.csv) and its half-open bins.
    got = assign_classes(
        seed_rules,
        ["car", "car", "car", "car", "suv", "pickup", "other", "car"],
        [1719.0, 1400.0, 1399.9, 1800.0, 2000.0, 2500.0, 1500.0, np.nan],
        [2825.0, 2700.0, 2500.0, 2900.0, 2800.0, 3500.0, 2700.0, 2700.0],
        [2018, 2009, 2010, 2012, 2015, 2003, 2015, 2015])
    assert got.tolist() == ["car-mid-2010on", "car-mid-pre2010", "car-small-2010on",
                            "car-large-2010on", "suv-large-2010on", "pickup-pre2010", None, None]


def _table(**overrides):
    row = {c: "" for c in CLASS_COLUMNS}
    row.update({"class": "x", "body_groups": "car"}, **overrides)
    return [row]


def test_first_match_wins():
    rules = parse_class_rules(_table(**{"class": "heavy", "test_weight_min_kg": "1500"})
                              + _table(**{"class": "any", "body_groups": "car;suv"}), source="t")
    assert assign_classes(rules, ["car", "suv", "car"], [1600, 1600, 1000], [0, 0, 0],
                          [0, 0, 0]).tolist() == ["heavy", "any", "any"]


@pytest.mark.parametrize(("overrides", "field"), [
    ({"class": ""}, "class"),
    ({"body_groups": "sedan"}, "body_groups"),
    ({"year_min": "new"}, "year_min"),
    ({"test_weight_min_kg": "2000", "test_weight_max_kg": "1000"}, "test_weight_min_kg"),
])
def test_bad_tables_name_line_and_field(overrides, field):
    with pytest.raises(InputError) as err:
        parse_class_rules(_table(**overrides), source="my.csv")
    assert err.value.field == field and err.value.record == "line 2"
    with pytest.raises(InputError, match="missing column"):
        parse_class_rules([{"class": "x"}], source="my.csv")


def test_class_statistics():
    # Source: linear-interpolation percentiles of 1…9 (numpy / SQL quantile_cont definition):
    # P10 = 1.8, median = 5, P90 = 8.2, IQR = 7 − 3 = 4.
    classes = ["a"] * 9 + ["b", "b", None]
    values = list(range(1, 10)) + [2.0, np.nan, 100.0]
    stats = {s.name: s for s in class_statistics(classes, values)}
    assert set(stats) == {"a", "b"}
    a = stats["a"]
    assert a.n == 9 and a.median == 5 and a.iqr == 4
    assert a.percentiles[10.0] == pytest.approx(1.8) and a.percentiles[90.0] == pytest.approx(8.2)
    assert stats["b"].n == 1 and stats["b"].median == 2.0
