"""Content hashes: BLAKE3 by default, SHA-256 on request for catalogs made before schema 5."""

from __future__ import annotations

import hashlib

import blake3
import pytest

from pycrash_data.io.hashing import HASH_ALGORITHM, content_hash, file_hash, hash_algorithm, hex_digest

#: BLAKE3 of the empty input, from the test vectors of the BLAKE3 specification
#: (github.com/BLAKE3-team/BLAKE3, test_vectors/test_vectors.json, input_len 0).
BLAKE3_EMPTY = "af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9adc112b7cc9a93cae41f3262"


def test_file_hash_matches_the_blake3_test_vector(tmp_path):
    empty = tmp_path / "empty"
    empty.write_bytes(b"")
    assert HASH_ALGORITHM == "blake3"
    assert file_hash(str(empty)) == f"blake3:{BLAKE3_EMPTY}"


def test_file_hash_of_a_file_larger_than_one_block(tmp_path):
    data = bytes(range(256)) * 10_000  # 2.56 MB: three blocks of 1 MiB
    path = tmp_path / "big"
    path.write_bytes(data)
    assert file_hash(str(path)) == "blake3:" + blake3.blake3(data).hexdigest()


@pytest.mark.parametrize("algorithm, reference", [("blake3", blake3.blake3), ("sha256", hashlib.sha256)])
def test_content_hash_frames_each_file_by_role_and_length_in_curve_order(algorithm, reference):
    framed = b"EV5\x003\x00abc" + b"1\x001\x00z" + b"2\x002\x00xy"
    expected = f"{algorithm}:{reference(framed).hexdigest()}"
    assert content_hash(b"abc", {2: b"xy", 1: b"z"}, algorithm) == expected
    assert content_hash(b"abc", {1: memoryview(b"z"), 2: b"xy"}, algorithm) == expected
    # moving a byte from one file to the next changes the hash (lengths are part of it)
    assert content_hash(b"abc", {1: b"zx", 2: b"y"}, algorithm) != expected


def test_hash_algorithm_names_the_prefix_and_refuses_others():
    assert hash_algorithm("blake3:" + BLAKE3_EMPTY) == "blake3"
    assert hash_algorithm("sha256:" + "0" * 64) == "sha256"
    assert hex_digest("blake3:" + BLAKE3_EMPTY) == BLAKE3_EMPTY
    for bad in ["md5:d41d8cd98f00b204e9800998ecf8427e", "0" * 64, ""]:
        with pytest.raises(ValueError, match="expected 'blake3:<hex>' or 'sha256:<hex>'"):
            hash_algorithm(bad)
