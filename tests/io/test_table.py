"""The Table: typed, equal-length columns; rows appended one at a time; its CSV form, written and read back."""

import json

import numpy as np
import pytest

from poregas.io import Table, read_csv, write_csv, write_json


def test_columns_take_their_declared_types_and_objects_become_typed_arrays():
    t = Table({"step": np.array([0.0, 1.0, 2.0]), "event": np.array(["", "haines", ""], dtype=object),
               "ok": [True, False, True], "n": np.array([1, 2, 3], np.int32)}, types={"step": int})
    assert t.types == {"step": "int64", "event": "str", "ok": "bool", "n": "int64"}
    assert t["step"].dtype == np.int64 and t["event"].dtype.kind == "U" and t["ok"].dtype == bool
    assert t["n"].dtype == np.int64 and t["step"].tolist() == [0, 1, 2]
    assert len(t) == 3 and t.columns == ("step", "event", "ok", "n") and list(t) == list(t.columns)
    assert all(v.dtype.kind != "O" for v in t.values())


def test_arrays_of_the_right_type_are_kept_without_a_copy():
    x = np.linspace(0.0, 1.0, 5)
    assert Table({"x": x})["x"] is x


@pytest.mark.parametrize("columns, types, words", [
    ({"a": [1.0, 2.0], "b": [1.0]}, None, ["column 'b' has 1 rows", "column 'a' has 2"]),
    ({"a": [0.5, 1.0]}, {"a": int}, ["column 'a'", "declared int64", "whole numbers"]),
    ({"a": ["x", "y"]}, {"a": float}, ["column 'a'", "declared float64"]),
    ({"a": np.array([1, "x"], dtype=object)}, None, ["column 'a'", "mixed"]),
    ({"a": np.zeros((2, 2))}, None, ["column 'a' must be 1-D", "(2, 2)"]),
    ({"a": [1.0]}, {"b": float}, ["types names column 'b'"]),
    ({"a": [1.0]}, {"a": complex}, ["column 'a'", "float64, int64, bool, str"]),
    ({"a": np.array([1 + 2j])}, None, ["column 'a'", "complex"]),
])
def test_bad_columns_are_refused_in_one_line_naming_the_column(columns, types, words):
    with pytest.raises((TypeError, ValueError)) as err:
        Table(columns, types)
    msg = str(err.value)
    assert "\n" not in msg and all(w in msg for w in words), msg


def test_rows_appended_one_by_one_make_the_table_of_the_columns():
    t = Table(types={"step": int, "sw": float, "event": str, "converged": bool})
    assert len(t) == 0 and t["sw"].dtype == np.float64
    rows = [{"step": k, "sw": 1.0 - 0.1 * k, "event": "haines" * (k % 2), "converged": k != 2} for k in range(5)]
    for r in rows:
        t.append(r)
    whole = Table({k: [r[k] for r in rows] for k in rows[0]})
    assert t == whole and t.rows() == rows
    assert t["event"].tolist() == ["", "haines", "", "haines", ""]  # widths grow as longer strings come
    t.append({"step": 5, "sw": 0.5, "event": "snap-off+melrose", "converged": True})
    assert t["event"][-1] == "snap-off+melrose" and len(t) == 6


def test_a_table_without_columns_takes_them_from_its_first_row():
    t = Table()
    t.append({"time": 0.0, "n_contacts": 3, "note": "start"})
    t.append({"time": 0.5, "n_contacts": 4, "note": ""})
    assert t.types == {"time": "float64", "n_contacts": "int64", "note": "str"} and len(t) == 2


@pytest.mark.parametrize("row, words", [
    ({"step": 1}, ["no column 'sw'"]),
    ({"step": 1, "sw": 0.5, "extra": 1}, ["column 'extra'"]),
    ({"step": 1.5, "sw": 0.5}, ["column 'step'", "declared int64", "1.5"]),
    ({"step": 1, "sw": "high"}, ["column 'sw'", "declared float64"]),
    ({"step": True, "sw": 0.5}, ["column 'step'", "declared int64"]),
])
def test_a_row_that_does_not_fit_is_refused_naming_the_column(row, words):
    t = Table(types={"step": int, "sw": float})
    with pytest.raises((TypeError, ValueError)) as err:
        t.append(row)
    assert all(w in str(err.value) for w in words), str(err.value)
    assert len(t) == 0  # nothing half-appended


def test_a_column_set_later_keeps_the_table_length_and_its_declared_type():
    t = Table({"k": [1, 2, 3]})
    t["c"] = [0.5, 1.5, 2.5]
    t["k"] = np.array([4.0, 5.0, 6.0])
    assert t.types == {"k": "int64", "c": "float64"} and t["k"].tolist() == [4, 5, 6]
    with pytest.raises(ValueError, match="column 'd' has 2 rows, the table has 3"):
        t["d"] = [1, 2]


def test_csv_is_written_in_the_format_of_write_csv_byte_for_byte(tmp_path):
    cols = {"step": np.array([0, 1]), "curvature": np.array([1.0 / 3.0, 2.5e-12]), "event": np.array(["", "haines"]),
            "converged": np.array([True, False]), "sw": np.array([np.nan, np.inf])}
    Table(cols).write_csv(tmp_path / "t.csv")
    write_csv(tmp_path / "d.csv", cols)
    text = (tmp_path / "t.csv").read_bytes()
    assert text == (tmp_path / "d.csv").read_bytes()
    assert text == b"step,curvature,event,converged,sw\n0,0.3333333333,,True,nan\n1,2.5e-12,haines,False,inf\n"


def test_read_csv_infers_each_column_type_and_never_gives_objects(tmp_path):
    path = tmp_path / "mixed.csv"
    path.write_text("i,f,special,b,s,labels,empty\n"
                    "1,1.5,nan,True,x,57,\n"
                    "-2,3,inf,false,y,,\n"
                    "+30,1e3,-inf,TRUE,1.0,12,\n")
    t = read_csv(path)
    assert t.types == {"i": "int64", "f": "float64", "special": "float64", "b": "bool", "s": "str",
                       "labels": "str", "empty": "str"}
    assert t["i"].tolist() == [1, -2, 30] and t["f"].tolist() == [1.5, 3.0, 1000.0]
    assert np.isnan(t["special"][0]) and t["special"][1:].tolist() == [np.inf, -np.inf]
    assert t["b"].tolist() == [True, False, True] and t["labels"].tolist() == ["57", "", "12"]
    assert all(v.dtype.kind != "O" for v in t.values())


def test_read_csv_of_a_header_alone_gives_empty_float_columns_or_the_declared_types(tmp_path):
    (tmp_path / "h.csv").write_text("a,b\n")
    t = read_csv(tmp_path / "h.csv", types={"b": str})
    assert len(t) == 0 and t.types == {"a": "float64", "b": "str"}


def test_declared_types_override_inference(tmp_path):
    path = tmp_path / "pqs.csv"
    path.write_text("step,converged,label\n0,1,7\n1,0,8\n")
    t = read_csv(path, types={"step": float, "converged": bool, "label": str})
    assert t["step"].dtype == np.float64 and t["converged"].tolist() == [True, False]
    assert t["label"].tolist() == ["7", "8"]


def test_a_table_written_with_17_digits_reads_back_bit_for_bit(tmp_path, seed):
    rng = np.random.default_rng(seed(3))
    t = Table({"x": rng.standard_normal(50) * 10.0 ** rng.integers(-30, 30, 50), "k": rng.integers(-9, 9, 50),
               "flag": rng.random(50) < 0.5, "name": np.array([f"g{k}" for k in range(50)])})
    t.write_csv(tmp_path / "t.csv", float_format="%.17g")
    assert read_csv(tmp_path / "t.csv") == t


@pytest.mark.parametrize("text, types, words", [
    ("a,b\n1,2\n3\n", None, [":3:", "1 fields, the header has 2"]),
    ("a,b\n1,2\n\n3,x\n", {"b": int}, [":4:", "column 'b'", "'x' is not int64"]),
    ("a,b\n1,2\n", {"c": float}, ["types names column 'c'"]),
    ("a,a\n1,2\n", None, [":1:", "column 'a' appears twice"]),
    ("", None, ["empty CSV file"]),
    ("a\nmaybe\n", {"a": bool}, [":2:", "'maybe' is not bool"]),
])
def test_a_bad_csv_file_is_one_line_naming_the_file_and_line(tmp_path, text, types, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        read_csv(path, types)
    msg = str(err.value)
    assert msg.startswith(str(path)) and "\n" not in msg and all(w in msg for w in words), msg


def test_a_non_utf8_csv_is_refused_naming_the_file(tmp_path):
    path = tmp_path / "latin.csv"
    path.write_bytes(b"name\ncaf\xe9\n")
    with pytest.raises(ValueError, match=r"latin\.csv: not UTF-8"):
        read_csv(path)


def test_write_json_writes_a_table_as_its_column_lists(tmp_path):
    write_json(tmp_path / "t.json", {"curve": Table({"k": [1, 2], "sw": [1.0, np.nan]})})
    assert json.loads((tmp_path / "t.json").read_text()) == {"curve": {"k": [1, 2], "sw": [1.0, None]}}
