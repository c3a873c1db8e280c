"""The EV5 codebook and the code tables are data, complete per section and extensible by the user."""

from __future__ import annotations

import pytest

from pycrash_data.errors import InputError
from pycrash_data.io.codebook import (
    BODY_GROUPS,
    CODEBOOK_ENV,
    SECTIONS,
    load_code_tables,
    load_codebook,
    normalize_code,
)


def test_field_counts_per_section():
    # Source: docs/nhtsa-format.md ("fixed count per section: TEST 20, VEHICLE 81, BARRIER 5,
    # OCCUPANT 44, RESTRAINT 7, INSTRUMENTATION 20"); exact.
    book = load_codebook()
    counts = {name: len(book.section(name)) for name in SECTIONS}
    assert counts == {"TEST": 20, "VEHICLE": 81, "BARRIER": 5, "OCCUPANT": 44, "RESTRAINT": 7,
                      "INSTRUMENTATION": 20}


@pytest.mark.parametrize("section, position, name", [
    # Source: docs/nhtsa-format.md field lists (NHTSA Test Reference Guide v5 Vol. I).
    ("TEST", 8, "TSTTYP"), ("TEST", 9, "TSTCFN"), ("TEST", 15, "CLSSPD"), ("TEST", 19, "TOTCRV"),
    ("VEHICLE", 11, "VEHTWT"), ("VEHICLE", 42, "VEHSPD"), ("VEHICLE", 44, "PDOF"), ("VEHICLE", 48, "DPD1"),
    ("VEHICLE", 53, "DPD6"), ("VEHICLE", 55, "LENCNT"), ("VEHICLE", 57, "CRHDST"), ("VEHICLE", 81, "VEHCOM"),
    ("INSTRUMENTATION", 2, "CURNO"), ("INSTRUMENTATION", 15, "NFP"), ("INSTRUMENTATION", 16, "NLP"),
    ("INSTRUMENTATION", 17, "DELT"), ("INSTRUMENTATION", 18, "DASTAT"), ("BARRIER", 2, "BARSHP"),
])
def test_field_positions(section, position, name):
    assert load_codebook().section(section)[position - 1].name == name


def test_every_field_has_type_unit_column_and_description():
    book = load_codebook()
    for section in SECTIONS:
        columns = [f.column for f in book.section(section)]
        assert len(set(columns)) == len(columns), section
        for f in book.section(section):
            assert f.unit and f.description and f.column, f


def test_given_codes_decode():
    # Source: docs/nhtsa-format.md (make 16 Toyota, 02 Ford; body 4S four-door sedan) and the NHTSA
    # UDS lookup tables LMAKE_DESC / LBODY_DESC (DeadParrot/NHTSA-Tools src/lib/code_tbl.for).
    tables = load_code_tables()
    assert tables.make_name("16") == "TOYOTA"
    assert tables.make_name("02") == "FORD"
    assert tables.make_name("2") == "FORD"
    assert tables.body("4S") == ("FOUR DOOR SEDAN", "car")
    assert tables.body("UV")[1] == "suv"
    assert tables.body("PU")[1] == "pickup"
    assert tables.model_name("16", "03") == "CAMRY"
    assert tables.make_name("97") is None
    assert tables.body("ZZ") is None


def test_body_groups_are_the_allowed_ones():
    groups = {group for _, group in load_code_tables().body_types.values()}
    assert groups <= set(BODY_GROUPS)


def test_user_tables_extend_and_override(tmp_path, monkeypatch):
    (tmp_path / "makes.csv").write_text("code,name\n97,EXAMPLE MOTORS\n16,TOYOTA MOTOR\n")
    (tmp_path / "body_types.csv").write_text("code,description,body_group\nXX,CROSSOVER,suv\n")
    monkeypatch.setenv(CODEBOOK_ENV, str(tmp_path))
    tables = load_code_tables()
    assert tables.make_name("97") == "EXAMPLE MOTORS"
    assert tables.make_name("16") == "TOYOTA MOTOR"
    assert tables.body("XX") == ("CROSSOVER", "suv")
    assert tables.body("4S") == ("FOUR DOOR SEDAN", "car")


def test_user_table_with_bad_group_is_refused(tmp_path):
    (tmp_path / "body_types.csv").write_text("code,description,body_group\nXX,CROSSOVER,lorry\n")
    with pytest.raises(InputError, match="body_group must be one of") as err:
        load_code_tables(tmp_path)
    assert err.value.record == "line 2" and err.value.field == "body_group"


def test_normalize_code():
    assert normalize_code(" 02 ") == "2"
    assert normalize_code("4s") == "4S"
    assert normalize_code("") is None
