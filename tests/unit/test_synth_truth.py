"""The generator's class-truth table and its agreement with the catalog's class table."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from pycrash_data.errors import InputError
from pycrash_data.io.codebook import load_code_tables
from pycrash_data.resources import vehicle_classes_csv
from pycrash_data.stiffness.classes import parse_class_rules
from pycrash_data.synth.corpus import check_vehicle_classes
from pycrash_data.synth.truth import DEFAULT_B0_MPS, TRUTH_COLUMNS, default_class_truth_csv, read_class_truth
from pycrash_data.synth.vehicles import draw_vehicles


def _rules():
    path = vehicle_classes_csv()
    return parse_class_rules(csv.DictReader(path.read_text().splitlines()), source=str(path))


def test_shipped_truth_covers_exactly_the_catalog_classes():
    truths = read_class_truth()
    assert [t.name for t in truths] == [r.name for r in _rules()]


def test_shipped_ranges_lie_inside_each_class_bins_and_body_group():
    # Source: pycrash_data/data/vehicle_classes.csv — bins [min, max), body groups per class;
    # io/codebook/body_types.csv gives the body group of each NHTSA body code.
    rules = {r.name: r for r in _rules()}
    tables = load_code_tables()
    for truth in read_class_truth():
        rule = rules[truth.name]
        assert tables.body(truth.body_code)[1] in rule.body_groups
        for (low, high), (lo, hi) in ((rule.test_weight_kg, truth.test_weight_kg),
                                      (rule.wheelbase_mm, truth.wheelbase_mm),
                                      (rule.year, truth.year)):
            assert low <= lo and hi < high


def test_every_drawn_vehicle_falls_in_its_own_class():
    # Source: first-match class assignment of the catalog (stiffness.classes.assign_classes) on the
    # vehicles as written (body code -> body group, VEHTWT, WHLBAS, YEAR).
    truths = read_class_truth()
    vehicles = draw_vehicles(truths, 20 * len(truths), np.random.default_rng(7), DEFAULT_B0_MPS)
    check_vehicle_classes(vehicles)  # raises on the first vehicle outside its class


def test_a_vehicle_outside_its_class_is_reported(tmp_path: Path):
    rows = list(csv.DictReader(default_class_truth_csv().read_text().splitlines()))
    first = dict(rows[0], test_weight_max_kg="1500")  # car-small ends at 1400 kg
    path = _write(tmp_path, [first])
    vehicles = draw_vehicles(read_class_truth(path), 10, np.random.default_rng(1), DEFAULT_B0_MPS)
    with pytest.raises(InputError, match="falls in class car-mid"):
        check_vehicle_classes(vehicles, source=str(path))


def test_class_unknown_to_the_catalog_is_reported(tmp_path: Path):
    rows = list(csv.DictReader(default_class_truth_csv().read_text().splitlines()))
    path = _write(tmp_path, [dict(rows[0], **{"class": "hovercraft"})])
    vehicles = draw_vehicles(read_class_truth(path), 2, np.random.default_rng(1), DEFAULT_B0_MPS)
    with pytest.raises(InputError, match="'hovercraft' is not a class"):
        check_vehicle_classes(vehicles)


def _write(tmp_path: Path, rows: list[dict]) -> Path:
    path = tmp_path / "truth.csv"
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=TRUTH_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return path


@pytest.mark.parametrize(("change", "field", "message"), [
    ({"a_n_per_m": "stiff"}, "a_n_per_m", "expected a number"),
    ({"year_min": "2011", "year_max": "2010"}, "year_min", "must not exceed"),
    ({"b_cv": "1.5"}, "b_cv", r"must be in \[0, 1\)"),
    ({"speed_min_kmh": "5"}, "speed_min_kmh", "must exceed b0"),
    ({"a_n_per_m": "200000"}, "a_n_per_m", "damaged width"),
    ({"test_weight_min_kg": "1050.5"}, "test_weight_min_kg", "integer"),
])
def test_bad_rows_name_the_line_and_field(tmp_path: Path, change: dict, field: str, message: str):
    rows = list(csv.DictReader(default_class_truth_csv().read_text().splitlines()))
    path = _write(tmp_path, [rows[0], dict(rows[1], **change)])
    with pytest.raises(InputError, match=message) as info:
        read_class_truth(path)
    assert info.value.record == "line 3" and info.value.field == field


def test_missing_column_and_repeated_class_are_reported(tmp_path: Path):
    path = tmp_path / "bad.csv"
    path.write_text("class,body_code\ncar,4S\n")
    with pytest.raises(InputError, match="missing column"):
        read_class_truth(path)
    rows = list(csv.DictReader(default_class_truth_csv().read_text().splitlines()))
    with pytest.raises(InputError, match="given twice"):
        read_class_truth(_write(tmp_path, [rows[0], rows[0]]))
