"""End to end against a known truth: synth 60 tests over 3 classes -> ingest -> derive -> compare.

The synthetic corpus is written in NHTSA's format with the stiffness each test was made from
(truth.json); ingestion and derivation know nothing of it. The comparison is therefore an exact
oracle for the whole chain: parsing, catalog, bias removal, CFC filtering, barrier sums, force-based
crush, Campbell A/B/G and the class statistics.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from pycrash_data.catalog.store import open_catalog
from pycrash_data.cli import main
from pycrash_data.synth import LoadingLaw, default_class_truth_csv

CLASSES = ("car-mid-2010on", "suv-small-2010on", "pickup-2010on")

if "derive" not in main.commands:
    pytest.skip("pycrash-data derive is not available", allow_module_level=True)

# three commands with process pools over 60 tests: 14 s on an idle 2-core machine, 40 s under load
pytestmark = pytest.mark.slow


def _run(*args: str) -> str:
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result.output


@pytest.fixture(scope="module")
def derived(tmp_path_factory):
    root = tmp_path_factory.mktemp("e2e")
    lines = default_class_truth_csv().read_text().splitlines()
    classes = root / "classes.csv"
    classes.write_text("\n".join([lines[0], *(row for row in lines[1:] if row.split(",")[0] in CLASSES)])
                       + "\n")
    corpus, catalog = root / "corpus", root / "catalog"
    pool = ("--executor", "process", "--workers", "2")
    # the legacy 4 x 9 wall keeps the corpus small (38 channels a test); the physics is the same
    _run("synth", "--out", str(corpus), "--tests", "60", "--seed", "1", "--classes", str(classes),
         "--wall", "4x9", *pool)
    _run("ingest", str(corpus), "--catalog", str(catalog), *pool)
    _run("derive", "--catalog", str(catalog), *pool)
    truth = json.loads((corpus / "truth.json").read_text())
    cat = open_catalog(catalog, read_only=True)
    try:
        con = cat.con
        assert con.sql("SELECT count(*) FROM derive_errors").fetchall() == [(0,)]
        stiffness = {row[0]: row[1:] for row in con.sql(
            "SELECT test_no, a_n_per_m, b_n_per_m2, g_n FROM stiffness "
            "WHERE default_params AND method = 'campbell'").fetchall()}
        by_class = {row[0]: row[1:] for row in con.sql(
            "SELECT class, n, a_median_n_per_m, b_median_n_per_m2, g_median_n "
            "FROM stiffness_by_class").fetchall()}
        curves = {}
        for test_no, crush, force in con.sql(
                "SELECT test_no, list(crush_m ORDER BY sample_no), list(force_n ORDER BY sample_no) "
                "FROM force_deflection WHERE selection = 'all' AND method = 'force' "
                "AND phase = 'loading' GROUP BY test_no").fetchall():
            curves[test_no] = (np.array(crush), np.array(force))
        summary = {row[0]: row[1:] for row in con.sql(
            "SELECT test_no, max_crush_m, restitution, energy_j, kinetic_energy_j "
            "FROM barrier_summary WHERE method = 'force'").fetchall()}
    finally:
        cat.close()
    return truth, stiffness, by_class, curves, summary


def test_per_test_campbell_stiffness_is_the_truth(derived):
    # Source: truth.json of the generator (A, B, G from which the crush was built). Tolerance 0.5 %:
    # DPD1-6 are whole millimetres as NHTSA writes them (<= 0.5 mm on ~450 mm of average crush moves
    # b1 by 0.1 % and B by 0.2 %).
    truth, stiffness, *_ = derived
    assert set(stiffness) == {t["test_no"] for t in truth["tests"]}
    for t in truth["tests"]:
        a, b, g = stiffness[t["test_no"]]
        assert a == pytest.approx(t["a_n_per_m"], rel=5e-3)
        assert b == pytest.approx(t["b_n_per_m2"], rel=5e-3)
        assert g == pytest.approx(t["g_n"], rel=5e-3)


def test_stiffness_by_class_medians_are_the_class_truth(derived):
    # Source: truth.json classes — the class A/B/G of the generator (population medians; rel 2 %) and
    # the medians of the generated tests (rel 0.5 %, the per-test tolerance).
    truth, _, by_class, *_ = derived
    assert set(by_class) == set(CLASSES)
    for c in truth["classes"]:
        n, a, b, g = by_class[c["class"]]
        assert n == c["n_tests"] == 20
        for derived_value, key in ((a, "a_n_per_m"), (b, "b_n_per_m2"), (g, "g_n")):
            assert derived_value == pytest.approx(c[key], rel=0.02)
            assert derived_value == pytest.approx(c[f"sample_median_{key}"], rel=5e-3)


def test_force_deflection_reproduces_the_loading_law(derived):
    # Source: truth.json loading_law of each test (the force-deflection law the motion was integrated
    # with). Relative RMS error of the force-based curve between 10 % and 90 % of the maximum crush
    # below 3 % (the CFC 60 filter and the cell noise are the only differences).
    truth, _, _, curves, _ = derived
    for t in truth["tests"]:
        crush, force = curves[t["test_no"]]
        law = LoadingLaw.from_dict(t["loading_law"])
        window = (crush >= 0.1 * law.max_crush_m) & (crush <= 0.9 * law.max_crush_m)
        assert window.sum() > 100
        expected = law.loading_force_n(crush[window])
        rms = np.sqrt(np.mean((force[window] - expected) ** 2) / np.mean(expected**2))
        assert rms < 0.03, t["test_no"]


def test_barrier_summary_matches_the_motion(derived):
    # Source: truth.json — maximum dynamic crush (rel 1 %) and restitution (rel 5 %: noise and bias of
    # 36 cells integrated over 0.3 s); docs/stiffness.md check: force-based energy to maximum crush
    # equals 1/2 m V^2 (rel 1 %).
    truth, *_, summary = derived
    for t in truth["tests"]:
        max_crush, restitution, energy, kinetic = summary[t["test_no"]]
        assert max_crush == pytest.approx(t["max_dynamic_crush_m"], rel=0.01)
        assert restitution == pytest.approx(t["restitution"], rel=0.05)
        assert energy == pytest.approx(kinetic, rel=0.01)
