"""The Executor seam, and ingestion giving the same catalog content with serial, process and dask."""

from __future__ import annotations

import hashlib
import operator

import pytest

from pycrash_data.catalog import ingest, open_catalog
from pycrash_data.errors import InputError
from pycrash_data.executors import make_executor

RUN_COLUMNS = "source_path, source_kind, source_hash, run_id, ingested_at"


def _fails_on_three(x: int) -> int:
    if x == 3:
        raise InputError("item", "three is refused", kind="three")
    return x * x


@pytest.mark.parametrize("kind", ["serial", "process"])
def test_map_orders_and_errors(kind):
    with make_executor(kind, workers=2) as ex:
        assert list(ex.map(abs, [-3, 1, -2], ordered=True)) == [3, 1, 2]
        assert sorted(ex.map(operator.neg, range(20))) == sorted(-x for x in range(20))
        with pytest.raises(InputError, match="three is refused") as err:
            list(ex.map(_fails_on_three, [1, 2, 3, 4], ordered=True))
        assert err.value.kind == "three"


def test_make_executor_refuses_bad_arguments():
    with pytest.raises(ValueError, match="executor must be one of"):
        make_executor("threads")
    with pytest.raises(ValueError, match="scheduler"):
        make_executor("process", scheduler="tcp://localhost:8786")


def _content(catalog_dir) -> dict[str, list]:
    with open_catalog(catalog_dir, read_only=True) as cat:
        q = cat.con.execute
        content = {"tests": q(f"SELECT * EXCLUDE ({RUN_COLUMNS}) FROM tests ORDER BY test_no").fetchall()}
        for table in ("vehicles", "barriers", "occupants", "restraints", "channels", "unknown_records"):
            content[table] = q(f"SELECT * FROM {table} ORDER BY ALL").fetchall()
        content["warnings"] = q("SELECT test_no, kind, record, field, message FROM ingest_errors "
                                "ORDER BY ALL").fetchall()
        tests = [r[0] for r in q("SELECT test_no FROM tests ORDER BY 1").fetchall()]
        content["signals"] = {}
        for test_no in tests:  # exact sample values, hashed per curve
            curves = cat.read_signals(test_no)
            content["signals"][test_no] = {c: hashlib.sha256(t.tobytes() + v.tobytes()).hexdigest()
                                           for c, (t, v) in curves.items()}
    return content


@pytest.fixture(scope="module")
def corpus(copy_sample, sample_zip, tmp_path_factory):
    root = tmp_path_factory.mktemp("exec")
    copy_sample(root / "src" / "second", 10147)
    (root / "src" / "v10146ascii.zip").write_bytes(sample_zip.read_bytes())
    return root / "src"


@pytest.fixture(scope="module")
def serial_content(corpus, tmp_path_factory):
    catalog_dir = tmp_path_factory.mktemp("serial") / "cat"
    assert ingest([corpus], catalog_dir, executor="serial").ok
    return _content(catalog_dir)


def test_process_equals_serial(corpus, serial_content, tmp_path):
    with make_executor("process", workers=2) as pool:  # an open executor is reused, not closed
        report = ingest([corpus], tmp_path / "cat", executor=pool)
        assert list(pool.map(abs, [-1])) == [1]
    assert report.ok and len(report.ingested) == 2
    assert _content(tmp_path / "cat") == serial_content
    with open_catalog(tmp_path / "cat", read_only=True) as cat:
        assert cat.con.execute("SELECT executor, workers FROM ingest_runs").fetchall() == [("process", 2)]


@pytest.mark.distributed
@pytest.mark.slow
def test_dask_local_cluster_equals_serial(corpus, serial_content, tmp_path):
    report = ingest([corpus], tmp_path / "cat", executor="dask", workers=2)
    assert report.ok and len(report.ingested) == 2
    assert _content(tmp_path / "cat") == serial_content


@pytest.mark.distributed
@pytest.mark.slow
def test_cli_dask_with_a_scheduler_address(corpus, serial_content, tmp_path):
    import logging

    from click.testing import CliRunner
    from distributed import LocalCluster

    from pycrash_data.cli import main

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        result = CliRunner().invoke(main, ["ingest", str(corpus), "--catalog", str(tmp_path / "cat"),
                                           "--executor", "dask", "--scheduler", cluster.scheduler_address])
    assert result.exit_code == 0, result.output
    assert "ingested 2, skipped 0, failed 0" in result.output
    assert _content(tmp_path / "cat") == serial_content
