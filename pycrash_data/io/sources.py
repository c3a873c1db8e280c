"""Find NHTSA tests on disk: a test folder, a ``vNNNNNascii.zip`` as NHTSA serves it, or a tree of both.

A test is a header ``<stem>.EV5`` plus channel files ``<stem>.001``, ``<stem>.002`` ... in the same
folder (or the same folder inside a zip); ``<stem>`` is letters then the test number (``v10146``).
Names are matched case-insensitively. :func:`discover` turns the paths a user gives into picklable
:class:`TestSource` descriptions (no file is read beyond a zip's directory) plus a list of
problems that make a path unusable (:class:`pycrash_data.errors.InputError` with ``kind``
``not_found``, ``not_a_test``, ``bad_zip``, ``unsafe_path``, ``missing_ev5``, ``no_test_files``).

Zips are never extracted: members are read into memory (:func:`read_source_files`). An archive with
a member name that is absolute or climbs out of its folder (``../``) is rejected whole, so nothing
is ever written outside the caller's folders.

Public API (stable): :class:`TestSource`, :func:`discover`, :func:`read_source_files`, :class:`ReadBuffer`,
:func:`test_file_name`.
"""

from __future__ import annotations

import os
import re
import zipfile
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import numpy as np

from pycrash_data.errors import InputError

_NAME_RE = re.compile(r"^(?P<stem>[A-Za-z]*(?P<no>\d+))\.(?P<ext>ev5|\d+)$", re.IGNORECASE)


def test_file_name(test_no: int, curno: int | None = None) -> str:
    """NHTSA file name of a test's header (``curno=None``) or of one curve: ``v10146.EV5``, ``v10146.001``."""
    return f"v{test_no:05d}.EV5" if curno is None else f"v{test_no:05d}.{curno:03d}"


@dataclass(frozen=True)
class TestSource:
    """Where the files of one test are.

    Attributes
    ----------
    kind : str
        ``"folder"`` or ``"zip"``.
    path : str
        The folder, or the zip file.
    ev5 : str
        Name of the header: file name in the folder, or member name in the zip.
    channels : tuple[tuple[int, str], ...]
        (curve number, file or member name) of every channel file found, by curve number.
    test_no_hint : int
        Test number from the file name.
    """

    kind: str
    path: str
    ev5: str
    channels: tuple[tuple[int, str], ...]
    test_no_hint: int

    @property
    def label(self) -> str:
        """Short name of the source for messages: the zip, or the header file."""
        return self.path if self.kind == "zip" else os.path.join(self.path, self.ev5)

    def member_label(self, name: str) -> str:
        """Name of one of its files for messages: ``archive.zip:member`` or ``folder/file``."""
        return f"{self.path}:{name}" if self.kind == "zip" else os.path.join(self.path, name)


def _group(names: Iterable[str], kind: str, path: str, problems: list[InputError]) -> list[TestSource]:
    """Group file names of one container by (folder, stem) into sources."""
    groups: dict[tuple[str, str], dict] = {}
    for name in names:
        if "/" in name:  # a zip member in a folder of the archive
            pure = PurePosixPath(name)
            parent, base = str(pure.parent), pure.name
        else:  # a file of a folder, or a zip member at the top (a path object per name is slow)
            parent, base = ".", name
        match = _NAME_RE.match(base)
        if not match:
            continue
        stem, number, ext = match.groups()
        key = (parent, stem.lower())
        group = groups.get(key)
        if group is None:
            group = groups[key] = {"ev5": None, "channels": [], "no": int(number)}
        if ext.isdigit():
            group["channels"].append((int(ext), name))
        else:  # EV5 in any case
            group["ev5"] = name
    sources = []
    for (folder, stem), group in sorted(groups.items()):
        where = f"{path}:{folder}/{stem}" if kind == "zip" else str(Path(path) / stem)
        if group["ev5"] is None:
            problems.append(InputError(where, f"{len(group['channels'])} channel file(s) {stem}.NNN but no "
                                       f"header {stem}.EV5", kind="missing_ev5"))
            continue
        sources.append(TestSource(kind, path, group["ev5"], tuple(sorted(group["channels"])), group["no"]))
    return sources


def _unsafe(name: str) -> bool:
    posix = name.replace("\\", "/")
    return (posix.startswith("/") or re.match(r"^[A-Za-z]:", posix) is not None
            or ".." in PurePosixPath(posix).parts)


def _zip_sources(path: Path, problems: list[InputError]) -> list[TestSource]:
    try:
        with zipfile.ZipFile(path) as archive:
            names = [info.filename for info in archive.infolist() if not info.is_dir()]
    except (zipfile.BadZipFile, OSError) as exc:
        problems.append(InputError(str(path), f"not a readable zip archive ({exc})", kind="bad_zip"))
        return []
    unsafe = [n for n in names if _unsafe(n)]
    if unsafe:
        problems.append(InputError(str(path), f"member {unsafe[0]!r} is an absolute path or climbs out of "
                                   "the archive folder; the archive is rejected and nothing is extracted",
                                   record=f"member {unsafe[0]}", kind="unsafe_path"))
        return []
    n_problems = len(problems)
    found = _group(names, "zip", str(path), problems)
    if not found and len(problems) == n_problems:
        problems.append(InputError(str(path), "the archive holds no NHTSA test (no vNNNNN.EV5)",
                                   kind="no_test_files"))
    return found


def _folder_sources(folder: Path, problems: list[InputError]) -> list[TestSource]:
    sources: list[TestSource] = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        files.sort()
        sources.extend(_group(files, "folder", root, problems))
        for name in files:
            if name.lower().endswith(".zip"):
                sources.extend(_zip_sources(Path(root) / name, problems))
    return sources


def discover(paths: Sequence[str | Path]) -> tuple[list[TestSource], list[InputError]]:
    """Find the tests under the given paths.

    Parameters
    ----------
    paths : sequence of str or pathlib.Path
        Test folders, zips, ``.EV5`` files, or folder trees holding any of them.

    Returns
    -------
    sources : list[TestSource]
        One per test found, in a stable order (path order, then sorted names).
    problems : list[InputError]
        One per path or group of files that cannot be a test.
    """
    sources: list[TestSource] = []
    problems: list[InputError] = []
    for given in paths:
        path = Path(given).absolute()
        if path.is_dir():
            n_sources, n_problems = len(sources), len(problems)
            sources.extend(_folder_sources(path, problems))
            if len(sources) == n_sources and len(problems) == n_problems:
                problems.append(InputError(str(path), "no NHTSA test (vNNNNN.EV5 or zip) under this folder",
                                           kind="no_test_files"))
        elif not path.exists():
            problems.append(InputError(str(path), "no such file or folder", kind="not_found"))
        elif path.suffix.lower() == ".zip":
            sources.extend(_zip_sources(path, problems))
        elif path.suffix.lower() == ".ev5":
            stem = path.stem.lower()
            siblings = [n for n in sorted(os.listdir(path.parent)) if n.lower().split(".")[0] == stem]
            sources.extend(_group(siblings, "folder", str(path.parent), problems))
        else:
            problems.append(InputError(str(path), "not a test folder, a .zip or a .EV5 file", kind="not_a_test"))
    return sources, problems


def _read_file(path: str) -> bytes:
    with open(path, "rb") as fh:
        return fh.read()


class ReadBuffer:
    """Memory reused by successive :func:`read_source_files` calls of one thread.

    The channel contents a read returns are views of this memory: they stay valid only until the
    next read with the same buffer. A worker that reads test after test saves the page faults of a
    fresh allocation (tens of MB) per test.
    """

    def __init__(self) -> None:
        self._array = np.empty(0, dtype=np.uint8)

    def take(self, size: int) -> memoryview:
        """``size`` bytes of the buffer (grown if needed: views of the previous memory stay valid)."""
        if self._array.size < size:
            self._array = np.empty(size, dtype=np.uint8)
        return memoryview(self._array)


def _read_into_one_buffer(paths: Sequence[str], buffer: ReadBuffer | None) -> list[memoryview | bytes]:
    """The content of several files, read into one allocation (fewer page faults than one ``bytes``
    per file); a view of each file's bytes, or the file's ``bytes`` if it changed size meanwhile."""
    sizes = [os.stat(path).st_size for path in paths]
    total = sum(sizes)
    view = buffer.take(total) if buffer is not None else memoryview(np.empty(total, dtype=np.uint8))
    contents: list[memoryview | bytes] = []
    offset = 0
    for path, size in zip(paths, sizes):
        fd = os.open(path, os.O_RDONLY)
        try:
            part = view[offset:offset + size]
            complete = os.readv(fd, [part]) == size and not os.read(fd, 1)
        finally:
            os.close(fd)
        contents.append(part if complete else _read_file(path))
        offset += size
    return contents


def read_source_files(source: TestSource, *,
                      buffer: ReadBuffer | None = None) -> tuple[bytes, dict[int, bytes | memoryview]]:
    """Read the header and every channel file of a source (zip members are read in memory).

    Parameters
    ----------
    source : TestSource
        The test.
    buffer : ReadBuffer, optional
        Memory to read the channel files of a folder into (default: a new allocation). The
        contents returned are then valid only until the next read with that buffer.

    Returns
    -------
    ev5 : bytes
        Content of the header.
    channels : dict[int, bytes or memoryview]
        Content of each channel file by curve number (bytes-like: the channel files of a folder are
        read into one buffer and given as views of it).

    Raises
    ------
    InputError
        A file cannot be read, or a zip member is corrupt (``kind="bad_zip"``).
    """
    if source.kind == "folder":
        try:
            ev5 = _read_file(os.path.join(source.path, source.ev5))
            contents = _read_into_one_buffer([os.path.join(source.path, name) for _, name in source.channels],
                                             buffer)
        except OSError as exc:
            raise InputError(source.label, f"cannot read the file ({exc})", kind="unreadable") from exc
        return ev5, {curno: data for (curno, _), data in zip(source.channels, contents)}
    try:
        with zipfile.ZipFile(source.path) as archive:
            return archive.read(source.ev5), {curno: archive.read(name) for curno, name in source.channels}
    except (zipfile.BadZipFile, zlib.error, OSError, EOFError) as exc:
        raise InputError(source.path, f"corrupt zip archive ({exc})", kind="bad_zip") from exc
