"""The sweep's output table: its columns, the cells of a row, the CSV (and Parquet) written
atomically, the rows of an earlier run read back for the resume."""

import csv
import io
import os
import tempfile

from .study import SHORTHANDS

# The study's own columns around the FMU's variables.
META_FIRST = ("point", "key")
META_LAST = ("initTime", "initCpuTime", "stepTime", "fmu", "worker", "warning", "error")


def columns_of(points, variables, old_columns=()):
    own = [s for s in SHORTHANDS if any(s in p["own"] for p in points)]
    cols = list(META_FIRST) + own + variables.inputs + variables.parameters + variables.outputs + list(META_LAST)
    return cols + [c for c in old_columns if c not in cols]


def text(value):
    """A CSV cell: floats in repr (reads back to the same double), Booleans as true/false."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def row_cells(point, result):
    cells = {"point": str(point["point"]), "key": point["key"]}
    cells.update({k: text(v) for k, v in point["own"].items()})
    cells.update({k: text(v) for k, v in point["values"].items()})
    cells.update({k: text(v) for k, v in result["values"].items()})
    cells.update({k: text(v) for k, v in result["outputs"].items()})
    for k in META_LAST:
        cells[k] = text(result.get(k))
    return cells


def read_output(path):
    """(columns, [row cells]) of an existing output CSV, or ((), []) when there is none."""
    if not path.is_file():
        return (), []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        return tuple(reader.fieldnames or ()), rows


def atomic_write(path, data):
    """Writes `data` (bytes) to `path` through a temporary file in the same directory and
    os.replace, so that a reader (or an interrupted sweep) sees the old file or the new one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_output(path, columns, rows, variables):
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows({c: r.get(c, "") for c in columns} for r in rows)
    atomic_write(path, buffer.getvalue().encode())
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    typed = {c: [typed_value(c, r.get(c, ""), variables) for r in rows] for c in columns}
    sink = pa.BufferOutputStream()
    pq.write_table(pa.table(typed), sink)
    atomic_write(path.with_suffix(".parquet"), sink.getvalue().to_pybytes())
    return True


def typed_value(column, cell, variables):
    if cell == "":
        return None
    v = variables.all.get(column)
    kind = v.type if v is not None else {"point": "Integer", "initTime": "Real", "initCpuTime": "Real", "stepTime": "Real",
                                          "mu": "Real"}.get(column, "String")
    if kind == "Real":
        return float(cell)
    if kind in ("Integer", "Enumeration"):
        return int(cell)
    if kind == "Boolean":
        return cell == "true"
    return cell
