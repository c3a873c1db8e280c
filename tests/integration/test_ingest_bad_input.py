"""A folder mixing good tests with every kind of bad input, built from the real sample in tmp_path.

The good tests land; each bad one is one ``ingest_errors`` row with its own specific message naming
the file (and record/field where there is one); nothing is written outside the catalog; the command
exits non-zero.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from click.testing import CliRunner

from pycrash_data.catalog import open_catalog
from pycrash_data.cli import main


def _edit(path: Path, old: bytes, new: bytes) -> None:
    data = path.read_bytes()
    assert old in data, (path, old)
    path.write_bytes(data.replace(old, new, 1))


def _replace_file(path: Path, data: bytes) -> None:
    path.unlink()  # the sample's channel files are hard links: never write through them
    path.write_bytes(data)


@pytest.fixture(scope="module")
def corpus(copy_sample, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("corpus") / "downloads"
    copy_sample(root / "good_10146")
    copy_sample(root / "good_10147", 10147)

    missing_ev5 = copy_sample(root / "missing_ev5", 20001)
    (missing_ev5 / "v20001.EV5").unlink()

    short = copy_sample(root / "short_record", 20002)
    _edit(short / "v20002.EV5", b"|4896|4263|3531|", b"\n")  # VEHICLE record cut after BX1

    non_numeric = copy_sample(root / "non_numeric", 20003)
    _edit(non_numeric / "v20003.EV5", b"|1719|1514|", b"|17x9|1514|")

    missing_channel = copy_sample(root / "missing_channel", 20004)
    (missing_channel / "v20004.001").unlink()

    line_count = copy_sample(root / "line_count", 20005)
    lines = (line_count / "v20005.002").read_bytes().splitlines(keepends=True)
    _replace_file(line_count / "v20005.002", b"".join(lines[:-10]))

    binary = copy_sample(root / "binary", 20006)
    (binary / "v20006.EV5").write_bytes(bytes(range(256)) * 64)

    empty = copy_sample(root / "empty", 20007)
    (empty / "v20007.EV5").write_bytes(b"")

    (root / "v20008ascii.zip").write_bytes(b"this is not a zip archive\n" * 10)

    with zipfile.ZipFile(root / "v20009ascii.zip", "w") as archive:
        archive.writestr("v20009.EV5", (non_numeric / "v20003.EV5").read_bytes())
        archive.writestr("../../escaped_v20009.001", "0\t0\n")
        archive.writestr("/tmp/absolute_v20009.002", "0\t0\n")

    twin = copy_sample(root / "twin_folder", 20010)
    with zipfile.ZipFile(root / "v20010ascii.zip", "w") as archive:
        for path in sorted(twin.iterdir()):
            data = path.read_bytes()
            if path.suffix == ".EV5":
                data = data.replace(b"|57.09|0|0|0|634|", b"|48.00|0|0|0|634|")
            archive.writestr(path.name, data)

    warned = copy_sample(root / "warnings", 20011)
    _edit(warned / "v20011.EV5", b"----- END -----", b"----- SPECIAL -----\nX|Y|Z\n----- END -----")
    _edit(warned / "v20011.EV5", b"ADVANCED RESEARCH LOAD CELL BARRIER", b"ADVANCED RESEARCH LOAD CELL BARRIER|EXTRA")

    channel_text = copy_sample(root / "channel_text", 20012)
    lines = (channel_text / "v20012.003").read_bytes().splitlines(keepends=True)
    lines[41] = b"-0.045900\tN/A\n"
    _replace_file(channel_text / "v20012.003", b"".join(lines))
    return root


@pytest.fixture(scope="module")
def ingested(corpus, tmp_path_factory):
    catalog_dir = tmp_path_factory.mktemp("bad") / "catalog"
    outside_before = {p for p in corpus.parent.parent.rglob("*")}
    result = CliRunner().invoke(main, ["ingest", str(corpus), "--catalog", str(catalog_dir), "--workers", "2"])
    new_outside = {p for p in corpus.parent.parent.rglob("*")} - outside_before
    new_outside = {p for p in new_outside if catalog_dir not in p.parents and p != catalog_dir}
    return catalog_dir, result, new_outside


def _errors(catalog_dir) -> dict[int | None, list[tuple]]:
    with open_catalog(catalog_dir, read_only=True) as cat:
        rows = cat.con.execute("SELECT test_no, severity, kind, source, record, field, message FROM ingest_errors "
                               "ORDER BY test_no, kind").fetchall()
    by_test: dict[int | None, list[tuple]] = {}
    for row in rows:
        by_test.setdefault(row[0], []).append(row[1:])
    return by_test


def test_exit_status_and_summary(ingested):
    _, result, _ = ingested
    assert result.exit_code == 1
    assert "ingested 3, skipped 0, failed 12" in result.output


def test_good_tests_land(ingested):
    catalog_dir, _, _ = ingested
    with open_catalog(catalog_dir, read_only=True) as cat:
        tests = cat.con.execute("SELECT test_no FROM tests ORDER BY 1").fetchall()
        assert [r[0] for r in tests] == [10146, 10147, 20011]
        per_test = cat.con.execute("SELECT test_no, count(DISTINCT curno), count(*) FROM signals "
                                   "GROUP BY 1 ORDER BY 1").fetchall()
        assert per_test == [(t, 630, 629 * 3500 + 1170) for t in (10146, 10147, 20011)]
        unknown = cat.con.execute("SELECT section, raw_record FROM unknown_records").fetchall()
        assert unknown == [("SPECIAL", "X|Y|Z")]


@pytest.mark.parametrize("test_no, kind, source_end, record, field, words", [
    (20001, "missing_ev5", "missing_ev5/v20001", None, None, "no header v20001.EV5"),
    (20002, "short_record", "short_record/v20002.EV5", "VEHICLE record 1 (line 7)", None, "expected 81"),
    (20003, "non_numeric", "non_numeric/v20003.EV5", "VEHICLE record 1 (line 7)", "VEHTWT", "'17x9'"),
    (20004, "missing_channel", "missing_channel/v20004.EV5", "curve 1", "DASTAT", "v20004.001 is missing"),
    (20005, "sample_count", "line_count/v20005.002", "curve 2", "NLP", "has 3490 samples but NFP -500 .. NLP 2999"),
    (20006, "binary", "binary/v20006.EV5", None, None, "NUL byte"),
    (20007, "empty_file", "empty/v20007.EV5", None, None, "empty"),
    (20008, "bad_zip", "v20008ascii.zip", None, None, "not a readable zip"),
    (20009, "unsafe_path", "v20009ascii.zip", "member", None, "nothing is extracted"),
    (20012, "non_numeric", "channel_text/v20012.003", "line 42", "value", "'-0.045900\\tN/A'"),
])
def test_each_bad_case_has_its_own_error(ingested, test_no, kind, source_end, record, field, words):
    catalog_dir, _, _ = ingested
    errors = [e for e in sum(_errors(catalog_dir).values(), []) if e[1] == kind and e[2].endswith(source_end)]
    assert len(errors) == 1, (kind, _errors(catalog_dir))
    severity, _, source, rec, fld, message = errors[0]
    assert severity == "error"
    assert (record is None or record in (rec or "")) and fld == field
    assert words in message


def test_same_test_from_two_sources_is_a_conflict(ingested):
    catalog_dir, _, _ = ingested
    conflicts = [e for e in _errors(catalog_dir).get(20010, []) if e[1] == "conflict"]
    assert sorted(Path(e[2]).name for e in conflicts) == ["v20010.EV5", "v20010ascii.zip"]
    with open_catalog(catalog_dir, read_only=True) as cat:
        assert cat.con.execute("SELECT count(*) FROM tests WHERE test_no = 20010").fetchone()[0] == 0


def test_warnings_are_recorded_and_the_test_lands(ingested):
    catalog_dir, _, _ = ingested
    warnings = sorted((e[1], e[4]) for e in _errors(catalog_dir)[20011] if e[0] == "warning")
    assert warnings == [("extra_field", "BARCOM"), ("unknown_section", None)]


def test_nothing_written_outside_the_catalog(ingested):
    catalog_dir, _, new_outside = ingested
    assert new_outside == set()
    assert not Path("/tmp/absolute_v20009.002").exists()
    assert not any(catalog_dir.parent.parent.rglob("escaped_v20009.001"))
    staging = catalog_dir / "signals" / "_staging"
    assert not staging.exists() or list(staging.iterdir()) == []


def test_every_failure_is_one_error_row(ingested):
    catalog_dir, _, _ = ingested
    with open_catalog(catalog_dir, read_only=True) as cat:
        n_errors = cat.con.execute("SELECT count(*) FROM ingest_errors WHERE severity = 'error'").fetchone()[0]
        run = cat.con.execute("SELECT n_found, n_ingested, n_failed, finished_at IS NOT NULL "
                              "FROM ingest_runs").fetchall()
    assert n_errors == 12
    assert run == [(12, 3, 12, True)]
