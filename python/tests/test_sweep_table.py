"""The sweep's output table: a row's cells read back to the values it was written from, and the
file is replaced whole (no FMU, no cluster)."""

import pathlib

from grinding_contact.sweep.study import fmu_variables
from grinding_contact.sweep.table import columns_of, read_output, row_cells, text, typed_value, write_output

DESCRIPTION = pathlib.Path(__file__).parent / "data" / "modelDescription.xml"


def test_a_row_reads_back_to_the_doubles_it_was_written_from(tmp_path):
    variables = fmu_variables(DESCRIPTION)
    point = {"point": 1, "key": "k1", "own": {"mu": 0.5}, "values": {"Fn": 9.3e3, "Ft": 0.5 * 9.3e3}}
    result = {"values": {"nWheels": 1, "wheel": "A46I8V"}, "outputs": {"lc": 0.1 + 0.2, "converged": False},
              "initTime": 1.25, "stepTime": None, "worker": "pid 1", "warning": "", "error": ""}
    columns = columns_of([point], variables, old_columns=("extra",))
    assert columns[:3] == ["point", "key", "mu"] and columns[-1] == "extra"
    out = tmp_path / "out" / "rows.csv"
    write_output(out, columns, [row_cells(point, result)], variables)
    read_columns, (row,) = read_output(out)
    assert list(read_columns) == columns
    assert typed_value("lc", row["lc"], variables) == 0.1 + 0.2
    assert (row["converged"], row["stepTime"], row["extra"]) == ("false", "", "")
    assert typed_value("point", row["point"], variables) == 1 and typed_value("mu", row["mu"], variables) == 0.5
    assert not list(out.parent.glob("*.tmp"))


def test_a_cell_is_the_shortest_text_of_its_double():
    assert (text(0.1 + 0.2), text(True), text(None), text(3)) == ("0.30000000000000004", "true", "", "3")


def test_no_earlier_output_is_no_rows(tmp_path):
    assert read_output(tmp_path / "none.csv") == ((), [])
