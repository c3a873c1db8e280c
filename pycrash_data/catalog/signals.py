"""The signal store: one Parquet file of samples per test, hive-partitioned by test number.

Layout under the catalog folder::

    signals/test_no=10146/data.parquet     columns curno (int32), t_s (float64), value (float64),
                                           rows sorted by curno then time
    signals/_staging/                      files being written; never visible through the view

The samples are stored as the doubles the parser made — exactly ``float()`` of each token — with
cheap encodings (:data:`WRITE_OPTIONS`): no dictionaries, times byte-stream-split, values plain with
snappy, min/max statistics on ``curno`` only (readers skip row groups by curve). Files written
with other encodings by earlier versions (zstd, dictionaries) have the same schema and are read
alike, so a catalog may hold both.

A test's file is written in three steps so that metadata and samples appear together or not at all:
a worker writes ``_staging/<random>.tmp`` and renames it ``_staging/test_no=N.<hash16>.parquet``
(``hash16``: the first 16 hex digits of the content hash; :func:`stage_signals`); the single DuckDB
writer commits the test's rows, which record the content hash; then it renames the staged file to
its final place (:func:`publish_signals`, atomic on one file system). :func:`recover_staging` runs
on every writable open: a staged file whose hash matches the committed test is published (the
previous run died between commit and rename), any other staged file is deleted. The ``signals`` view
(:func:`signals_view_sql`) reads only final files.
"""

from __future__ import annotations

import os
import re
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from pycrash_data.io.hashing import hex_digest

STAGING = "_staging"
FILE_NAME = "data.parquet"
_STAGED_RE = re.compile(r"^test_no=(\d+)\.([0-9a-f]{16})\.parquet$")
ROW_GROUP_ROWS = 262_144

SIGNALS_SCHEMA = pa.schema([("curno", pa.int32()), ("t_s", pa.float64()), ("value", pa.float64())])

#: Encodings chosen by measurement (BENCHMARKS.md, NHTSA ingestion): curve numbers plain + lz4 (runs
#: of one value) with min/max statistics so readers skip row groups by curve; times byte-stream-split
#: + lz4; values plain + snappy. No dictionaries and no other statistics: they cost more to write
#: than they save.
WRITE_OPTIONS = {
    "use_dictionary": False,
    "column_encoding": {"curno": "PLAIN", "t_s": "BYTE_STREAM_SPLIT", "value": "PLAIN"},
    "compression": {"curno": "lz4", "t_s": "lz4", "value": "snappy"},
    "write_statistics": ["curno"],
    "row_group_size": ROW_GROUP_ROWS,
}


def final_path(signals_root: Path, test_no: int) -> Path:
    """Final Parquet file of a test."""
    return signals_root / f"test_no={test_no}" / FILE_NAME


def stage_signals(staging_dir: Path, test_no: int, content_hash: str, curnos: np.ndarray,
                  counts: np.ndarray, t_s: np.ndarray, values: np.ndarray) -> Path:
    """Write a test's samples to the staging folder.

    Parameters
    ----------
    staging_dir : pathlib.Path
        ``<catalog>/signals/_staging``.
    test_no : int
        NHTSA test number.
    content_hash : str
        Content hash of the test (the first 16 hex digits of its digest name the staged file).
    curnos, counts : numpy.ndarray
        Curve numbers and their sample counts, in the order of the samples.
    t_s, values : numpy.ndarray
        Concatenated sample times [s] and values.

    Returns
    -------
    pathlib.Path
        The staged file.
    """
    staging_dir.mkdir(parents=True, exist_ok=True)
    curve = np.repeat(curnos.astype(np.int32), counts)
    order = np.argsort(curve, kind="stable") if np.any(np.diff(curnos) < 0) else slice(None)
    table = pa.Table.from_arrays([pa.array(curve[order]), pa.array(t_s[order]), pa.array(values[order])],
                                 schema=SIGNALS_SCHEMA)
    tmp = staging_dir / f"{uuid.uuid4().hex}.tmp"
    pq.write_table(table, tmp, **WRITE_OPTIONS)
    staged = staging_dir / f"test_no={test_no}.{hex_digest(content_hash)[:16]}.parquet"
    os.replace(tmp, staged)
    return staged


def publish_signals(staged: Path, signals_root: Path, test_no: int) -> Path:
    """Move a staged file to its final place (atomic rename); returns the final path."""
    target = final_path(signals_root, test_no)
    target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(staged, target)
    return target


def remove_signals(signals_root: Path, test_no: int) -> None:
    """Delete a test's final file and its partition folder, if present."""
    target = final_path(signals_root, test_no)
    target.unlink(missing_ok=True)
    try:
        target.parent.rmdir()
    except OSError:
        pass


def recover_staging(signals_root: Path, committed: dict[int, str]) -> tuple[list[int], int]:
    """Finish or discard what an interrupted ingestion left in the staging folder.

    Parameters
    ----------
    signals_root : pathlib.Path
        ``<catalog>/signals``.
    committed : dict[int, str]
        Content hash of every test in the catalog, by test number.

    Returns
    -------
    published : list[int]
        Tests whose staged file was moved into place.
    removed : int
        Number of staged or temporary files deleted.
    """
    staging = signals_root / STAGING
    published, removed = [], 0
    if not staging.is_dir():
        return published, removed
    for path in sorted(staging.iterdir()):
        match = _STAGED_RE.match(path.name)
        if match and hex_digest(committed.get(int(match.group(1))) or "").startswith(match.group(2)):
            publish_signals(path, signals_root, int(match.group(1)))
            published.append(int(match.group(1)))
        elif path.is_file():
            path.unlink()
            removed += 1
    return published, removed


def has_signal_files(signals_root: Path) -> bool:
    """Whether at least one final signal file exists."""
    return any(signals_root.glob(f"test_no=*/{FILE_NAME}"))


def signals_view_sql(signals_root: Path, *, temporary: bool = False) -> str:
    """``CREATE VIEW signals`` over the final Parquet files (an empty view when there are none)."""
    kind = "TEMP VIEW" if temporary else "VIEW"
    if has_signal_files(signals_root):
        pattern = str(signals_root / f"test_no=*/{FILE_NAME}").replace("'", "''")
        body = (f"SELECT CAST(test_no AS INTEGER) AS test_no, CAST(curno AS INTEGER) AS curno, t_s, value "
                f"FROM read_parquet('{pattern}', hive_partitioning = true)")
    else:
        body = ("SELECT CAST(NULL AS INTEGER) AS test_no, CAST(NULL AS INTEGER) AS curno, "
                "CAST(NULL AS DOUBLE) AS t_s, CAST(NULL AS DOUBLE) AS value WHERE false")
    return f"CREATE OR REPLACE {kind} signals AS {body}"


def read_test_signals(signals_root: Path, test_no: int,
                      curnos: list[int] | None = None) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Samples of one test as numpy arrays.

    Parameters
    ----------
    signals_root : pathlib.Path
        ``<catalog>/signals``.
    test_no : int
        NHTSA test number.
    curnos : list[int], optional
        Curves to read (default all); curves without samples are absent from the result.

    Returns
    -------
    dict[int, tuple[numpy.ndarray, numpy.ndarray]]
        ``{curno: (t_s [s], values)}``.
    """
    path = final_path(signals_root, test_no)
    if not path.exists():
        return {}
    filters = [("curno", "in", [int(c) for c in curnos])] if curnos is not None else None
    table = pq.read_table(path, filters=filters)
    curve = table.column("curno").to_numpy()
    t_s = table.column("t_s").to_numpy()
    values = table.column("value").to_numpy()
    if curve.size == 0:
        return {}
    starts = np.flatnonzero(np.concatenate(([True], curve[1:] != curve[:-1])))
    ends = np.append(starts[1:], curve.size)
    return {int(curve[a]): (t_s[a:b], values[a:b]) for a, b in zip(starts, ends)}


def delete_staged(path: str | Path | None) -> None:
    """Remove a staged file that will not be published (failed or conflicting test)."""
    if path:
        Path(path).unlink(missing_ok=True)

