"""A study file, read and checked against the FMU before anything runs: its points (a [grid],
[[points]] and [fixed] of TOML, or the rows of a CSV), the shorthands `dressing` and `mu`
expanded, every name and value held against the FMU's modelDescription.xml; the groups of
points that share every parameter (one FMU instance each)."""

import csv
import difflib
import hashlib
import itertools
import json
import math
import pathlib
import tomllib

from ..paths import VALIDATION_CASES

DRESSINGS_CSV = VALIDATION_CASES
SHORTHANDS = ("dressing", "mu")
DRESSING_NAMES = {"C": "C", "coarse": "C", "M": "M", "medium": "M", "F": "F", "fine": "F"}


class StudyError(Exception):
    """A study file that cannot run; the message names the point, variable, value and what is
    allowed."""


class Variables:
    """The settable variables (parameters, inputs) and the outputs of the FMU, as its
    modelDescription.xml declares them."""

    def __init__(self, description):
        self.all = {v.name: v for v in description.modelVariables}
        self.settable = {n: v for n, v in self.all.items() if v.causality in ("parameter", "input")}
        self.parameters = [n for n, v in self.all.items() if v.causality == "parameter"]
        self.inputs = [n for n, v in self.all.items() if v.causality == "input"]
        self.outputs = [n for n, v in self.all.items() if v.causality == "output"]
        self.display = {}
        for unit in description.unitDefinitions:
            for d in unit.displayUnits:
                self.display[(unit.name, d.name)] = (d.factor, d.offset)

    def check(self, name, value, where):
        """The value of FMU variable `name` as the FMU type takes it (float, int, bool, str),
        or StudyError naming `where`, the variable, the value and what is allowed."""
        v = self.settable.get(name)
        if v is None:
            if name in self.all:
                raise StudyError(f"{where}: {name} is an {self.all[name].causality} of the FMU, "
                                 "not a parameter or input: a study cannot set it")
            allowed = list(self.settable) + list(SHORTHANDS)
            close = difflib.get_close_matches(name, allowed, n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise StudyError(f"{where}: unknown variable {name!r}{hint}: the FMU's parameters and "
                             f"inputs are {', '.join(self.settable)}; shorthands: {', '.join(SHORTHANDS)}")
        if v.type == "Real":
            x = _number(value, float, where, name)
            self._range(v, x, where)
            return x
        if v.type == "Integer":
            x = _number(value, int, where, name)
            self._range(v, x, where)
            return x
        if v.type == "Boolean":
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0"):
                return value.strip().lower() in ("true", "1")
            raise StudyError(f"{where}: {name} = {value!r}: a Boolean, allowed true or false")
        if v.type == "Enumeration":
            items = {i.name: int(i.value) for i in v.declaredType.items}
            text = ", ".join(f"{k} ({n})" for k, n in items.items())
            if isinstance(value, str) and value.strip() in items:
                return items[value.strip()]
            try:
                x = _number(value, int, where, name)
            except StudyError:
                x = None
            if x in items.values():
                return x
            raise StudyError(f"{where}: {name} = {value!r}: allowed one of {text}")
        if not isinstance(value, str):
            raise StudyError(f"{where}: {name} = {value!r}: a String, give it in quotes")
        return value

    def _range(self, v, x, where):
        lo = float(v.min) if v.min is not None else None
        hi = float(v.max) if v.max is not None else None
        if not math.isfinite(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
            allowed = {(True, True): f"{v.min} <= {v.name} <= {v.max}",
                       (True, False): f"{v.name} >= {v.min} (finite)",
                       (False, True): f"{v.name} <= {v.max} (finite)",
                       (False, False): "a finite value"}[(lo is not None, hi is not None)]
            unit = f" [{v.unit}]" if v.unit else ""
            raise StudyError(f"{where}: {v.name} = {x!r}{unit} is out of the FMU's declared range: "
                             f"allowed {allowed}")

    def to_display(self, name, value):
        """(value in the variable's display unit, unit name) for tables and plots."""
        v = self.all[name]
        display = getattr(v, "displayUnit", None)
        if v.unit and display and (v.unit, display) in self.display and isinstance(value, float):
            factor, offset = self.display[(v.unit, display)]
            return value * factor + offset, display
        return value, v.unit or ""


def _number(value, kind, where, name):
    if isinstance(value, bool):
        raise StudyError(f"{where}: {name} = {value!r}: a number, not a Boolean")
    if isinstance(value, str):
        text = value.strip()
        try:
            value = int(text) if kind is int else float(text)
        except ValueError:
            raise StudyError(f"{where}: {name} = {value!r}: not {'a whole number' if kind is int else 'a number'}") from None
    if kind is int:
        if isinstance(value, float):
            if not value.is_integer():
                raise StudyError(f"{where}: {name} = {value!r}: an Integer, allowed whole numbers only")
            value = int(value)
        if not isinstance(value, int):
            raise StudyError(f"{where}: {name} = {value!r}: an Integer")
        return value
    if not isinstance(value, (int, float)):
        raise StudyError(f"{where}: {name} = {value!r}: a Real number")
    return float(value)


def fmu_variables(fmu):
    from fmpy import read_model_description

    return Variables(read_model_description(str(fmu)))


def dressings(path=DRESSINGS_CSV):
    """{C|M|F: {"a_d": m, "f_d": m, "u_d": -}}: the dresser settings of the paper's dressing
    conditions, from the validation cases (which must agree over the wheels)."""
    table = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            # Scaled in decimal (20 um -> 2e-05 m exactly as written, not 20 * 1e-6).
            values = {"a_d": float(row["a_d_um"].strip() + "e-6"),
                      "f_d": float(row["f_d_mm_per_rev"].strip() + "e-3"), "u_d": float(row["u_d"])}
            known = table.setdefault(row["dressing"], values)
            if known != values:
                raise StudyError(f"{path}: dressing {row['dressing']} has two sets of dresser "
                                 f"settings ({known} and {values}, case {row['case']})")
    return table


def read_points(path):
    """The points of a study file as written: a list of (label, {name: raw value})."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise StudyError(f"{path}: no such study file")
    if path.suffix.lower() == ".csv":
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            raise StudyError(f"{path}: no points (a CSV study is a header of variable names and one row per point)")
        return [(f"{path.name} row {i + 2}",
                 {k.strip(): v.strip() for k, v in row.items() if k and v is not None and v.strip() != ""})
                for i, row in enumerate(rows)]
    if path.suffix.lower() != ".toml":
        raise StudyError(f"{path}: a study file is .toml or .csv")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: not valid TOML: {e}") from None
    unknown = set(doc) - {"grid", "points", "fixed"}
    if unknown:
        raise StudyError(f"{path}: unknown section(s) {', '.join(sorted(unknown))}: allowed [grid], [[points]], [fixed]")
    fixed = doc.get("fixed", {})
    grid = doc.get("grid", {})
    explicit = doc.get("points", [])
    if not isinstance(fixed, dict) or not isinstance(grid, dict) or not isinstance(explicit, list):
        raise StudyError(f"{path}: [grid] and [fixed] are tables, [[points]] an array of tables")
    points = []
    if grid:
        axes = [(k, v if isinstance(v, list) else [v]) for k, v in grid.items()]
        for k, values in axes:
            if not values:
                raise StudyError(f"{path}: [grid] {k} = []: a grid axis needs at least one value")
        for combo in itertools.product(*(values for _, values in axes)):
            points.append(dict(zip((k for k, _ in axes), combo)))
    for i, p in enumerate(explicit):
        if not isinstance(p, dict):
            raise StudyError(f"{path}: [[points]] entry {i + 1} is not a table")
        points.append(dict(p))
    if not points:
        raise StudyError(f"{path}: no points: give a [grid] or [[points]]")
    out = []
    for i, p in enumerate(points):
        out.append((f"{path.name} point {i + 1}", {**fixed, **p}))
    return out


def expand(label, raw, variables, dressing_table):
    """(the point's own values incl. shorthands, the FMU values it sets), checked."""
    given = dict(raw)
    fmu = {}
    if "dressing" in given:
        name = DRESSING_NAMES.get(str(given["dressing"]).strip())
        if name is None:
            raise StudyError(f"{label}: dressing = {given['dressing']!r}: allowed C, M, F (or coarse, medium, fine)")
        clash = [k for k in dressing_table[name] if k in given]
        if clash:
            raise StudyError(f"{label}: dressing = {name} sets {', '.join(dressing_table[name])}; "
                             f"the point also gives {', '.join(clash)}: give one or the other")
        given["dressing"] = name
        fmu.update(dressing_table[name])
    if "mu" in given:
        mu = _number(given["mu"], float, label, "mu")
        if not math.isfinite(mu) or mu < 0:
            raise StudyError(f"{label}: mu = {mu!r}: allowed mu >= 0 (finite)")
        if "Ft" in given:
            raise StudyError(f"{label}: both mu and Ft given: mu sets Ft = mu * Fn, give one or the other")
        given["mu"] = mu
    for name, value in given.items():
        if name not in SHORTHANDS:
            fmu[name] = variables.check(name, value, label)
    if "mu" in given:
        fn = fmu.get("Fn", float(variables.all["Fn"].start))
        fmu["Ft"] = variables.check("Ft", given["mu"] * fn, f"{label} (Ft = mu * Fn)")
    for name in dressing_table.get(given.get("dressing"), {}):
        variables.check(name, fmu[name], f"{label} (dressing {given['dressing']})")
    own = {k: v for k, v in given.items() if k in SHORTHANDS}
    return own, fmu


def point_key(fmu_values):
    """A stable identity of a point: its FMU values (the resume key)."""
    text = json.dumps({k: fmu_values[k] for k in sorted(fmu_values)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load_study(path, fmu):
    """The study's points, checked against the FMU: a list of dicts with "point" (1-based),
    "label", "own" (shorthand values), "values" (FMU values) and "key"."""
    variables = fmu_variables(fmu)
    table = dressings()
    points, seen = [], {}
    for i, (label, raw) in enumerate(read_points(path), start=1):
        own, values = expand(label, raw, variables, table)
        key = point_key(values)
        if key in seen:
            raise StudyError(f"{label} repeats {seen[key]} (same values {values})")
        seen[key] = label
        points.append({"point": i, "label": label, "own": own, "values": values, "key": key})
    return variables, points


def groups_of(points, variables):
    """The points that share every parameter value, in order of first appearance: a list of
    (parameters, [point, ...])."""
    parameter_names = set(variables.parameters)
    groups = {}
    for p in points:
        params = {k: v for k, v in p["values"].items() if k in parameter_names}
        groups.setdefault(json.dumps(params, sort_keys=True), (params, []))[1].append(p)
    return list(groups.values())
