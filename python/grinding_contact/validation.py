"""Steps GrindingContact.fmu with fmpy's simulate_fmu through the validation cases and writes
the outputs per case, under the library's field names, to target/validation/fmu_outputs.json
(the input of `grindcontact validate --from`).

One simulation per wheel and dressing: the parameters and the start loads of its first case
(from the case-values binary, i.e. the FMU's own variable table), the depths of cut as an
input table with a step at every whole second (repeated time points), output interval 1 s.
Case k of a simulation is its loads on [k, k+1]; its outputs are those recorded at t = 0
(after initialisation) for the first case and at t = k + 1 (after the step with its loads)
for the others. Where the cases of one wheel and dressing differ in a fixed parameter (the
table's h_cu,MAX is given per depth of cut), a fixed parameter cannot change in one
simulation: the cases are then split into simulations of equal parameters and the script says
so, unless --one-per-group keeps the first case's parameters for all (as the library's own
`grindcontact validate` run does).

The command is scripts/validate_fmu.py (run by scripts/validate).
"""

import argparse
import fnmatch
import json
import math
import pathlib
import re
import subprocess
import time

import numpy as np

from .driver import STATUS_NAMES, simulate_logged
from .paths import FMU_DEFAULT, ROOT, target_dir

OUT_DEFAULT = ROOT / "target" / "validation" / "fmu_outputs.json"
INPUTS = ("Fn", "Ft", "a")
# Fields of ContactOutputs that no FMU output carries; grindcontact needs every field, so they
# are written with this filler and listed under "_not_from_fmu" of each case.
NOT_FROM_FMU = {"tip_overloaded": False}
INDEXED = re.compile(r"^(\w+)\[(\d+)\]$")


def release_binary(name):
    path = target_dir() / "release" / name
    if not path.is_file():
        raise SystemExit(f"{path} not found: cargo build --release --workspace first")
    return path


def case_values(name, wheels=0, binary=None):
    """The FMU values of case `name` (see modelDescription/src/bin/case-values.rs)."""
    command = [str(binary or release_binary("case-values")), name]
    if wheels:
        command += ["--wheels", str(wheels)]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def list_cases(binary=None):
    """[{"case": name, "group": wheel-dressing}, ...] in file order."""
    command = [str(binary or release_binary("case-values")), "--list"]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def plan(names_by_group, values, one_per_group=False):
    """The simulations: a list of (group, [case values]) and notes on the splits. Within a
    group, consecutive cases share a simulation while their parameters agree."""
    simulations, notes = [], []
    for group, names in names_by_group.items():
        runs = [[values[names[0]]]]
        for name in names[1:]:
            first = runs[-1][0]
            differ = {k: (values[name]["parameters"][k], v) for k, v in first["parameters"].items()
                      if values[name]["parameters"][k] != v}
            if differ and not one_per_group:
                text = ", ".join(f"{k} {a!r} (not {b!r})" for k, (a, b) in differ.items())
                notes.append(f"{name} differs from {first['case']} in the fixed parameters {text}: "
                             "simulated on its own")
                runs.append([values[name]])
            else:
                if differ:
                    text = ", ".join(f"{k} {b!r} (its own: {a!r})" for k, (a, b) in differ.items())
                    notes.append(f"{name} simulated with the parameters of {first['case']}: {text}")
                runs[-1].append(values[name])
        simulations.extend((group, run) for run in runs)
    return simulations, notes


def input_table(cases):
    """Loads of case k held on [k, k+1]; at t = k the table repeats the time point (fmpy's
    step convention: before the step the left value, at and after it the right one)."""
    rows = []
    for k, case in enumerate(cases):
        loads = tuple(float(case["inputs"][n]) for n in INPUTS)
        rows.append((float(k),) + loads)
        rows.append((float(k + 1),) + loads)
    dtype = [("time", np.float64)] + [(n, np.float64) for n in INPUTS]
    return np.array(rows, dtype=dtype)


def python_value(x):
    """A recorded numpy scalar as the Python value (float, int or bool) it holds exactly."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    return float(x)


def simulate(fmu, cases):
    """One simulate_fmu through `cases` (case values with equal parameters); returns
    {case name: {FMU output name: value}}, the warnings of the run and the FMU's log
    messages ("STATUS: message")."""
    names = list(cases[0]["outputs"]) + list(cases[0]["integer_outputs"])
    start_values = dict(cases[0]["parameters"])
    start_values.update(cases[0]["inputs"])
    n = len(cases)
    log = []

    def logger(component, instance_name, status, category, message):
        label = STATUS_NAMES[status]
        log.append(f"{label}: {message.decode('utf-8', 'replace')}")

    result = simulate_logged(fmu, logger, start_time=0.0, stop_time=float(n), output_interval=1.0,
                             input=input_table(cases), start_values=start_values, output=names)
    times = [float(t) for t in result["time"]]
    if times != [float(k) for k in range(n + 1)]:
        raise RuntimeError(f"simulate_fmu recorded at {times}, expected 0 .. {n} s")
    rows = [{name: python_value(result[name][i]) for name in names} for i in range(n + 1)]
    warnings = []
    if rows[1] != rows[0]:
        changed = [k for k in names if rows[1][k] != rows[0][k]]
        warnings.append(f"{cases[0]['case']}: a step with unchanged loads changed {changed}")
    out = {cases[0]["case"]: rows[0]}
    for k, case in enumerate(cases[1:], start=1):
        out[case["case"]] = rows[k + 1]
    return out, warnings, log


def contact_outputs(values, fmu_outputs):
    """The FMU outputs of one case as a ContactOutputs object (library field names)."""
    obj = {}
    for name, field in values["outputs"].items():
        m = INDEXED.match(field)
        if m:
            array = obj.setdefault(m.group(1), [])
            index = int(m.group(2))
            array.extend([None] * (index + 1 - len(array)))
            array[index] = fmu_outputs[name]
        else:
            obj[field] = fmu_outputs[name]
    # An Integer output whose field no Real output gives (nUnconverged: unconverged_wheels) is
    # that field exactly; one that rounds a Real field (Nc: contacts_mean) is not read back.
    for name, field in values["integer_outputs"].items():
        if field not in obj:
            obj[field] = fmu_outputs[name]
    for field, value in obj.items():
        if isinstance(value, list) and any(v is None for v in value):
            raise RuntimeError(f"{values['case']}: {field} has gaps in the FMU outputs")
    for field, filler in NOT_FROM_FMU.items():
        obj.setdefault(field, filler)
    obj["_not_from_fmu"] = sorted(NOT_FROM_FMU)
    return obj


def write_json(path, value):
    """JSON with Python's float repr, the shortest text that reads back to the same double."""
    path.parent.mkdir(parents=True, exist_ok=True)
    for v in _floats(value):
        if not math.isfinite(v):
            raise RuntimeError(f"{path}: non-finite value {v} (JSON has none)")
    path.write_text(json.dumps(value, indent=2) + "\n")


def _floats(value):
    if isinstance(value, float):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _floats(v)
    elif isinstance(value, list):
        for v in value:
            yield from _floats(v)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wheels", type=int, default=0, help="random wheels per case (default: the model's)")
    parser.add_argument("--cases", default="*", help="glob of the case names (default: all)")
    parser.add_argument("--fmu", type=pathlib.Path, default=FMU_DEFAULT)
    parser.add_argument("--out", type=pathlib.Path, default=OUT_DEFAULT)
    parser.add_argument("--case-values", type=pathlib.Path, default=None,
                        help="the case-values binary (default: target/release/case-values)")
    parser.add_argument("--one-per-group", action="store_true",
                        help="one simulation per wheel and dressing even where fixed parameters differ")
    args = parser.parse_args(argv)
    if args.wheels < 0:
        parser.error("--wheels must be >= 1 (0: the model's default)")
    if not args.fmu.is_file():
        raise SystemExit(f"validate_fmu: {args.fmu} not found: pack it with package-fmu first")

    names_by_group = {}
    for row in list_cases(args.case_values):
        if fnmatch.fnmatchcase(row["case"], args.cases):
            names_by_group.setdefault(row["group"], []).append(row["case"])
    if not names_by_group:
        raise SystemExit(f"validate_fmu: no validation case matches {args.cases!r}")
    values = {name: case_values(name, args.wheels, args.case_values) for names in names_by_group.values() for name in names}
    wheels = values[next(iter(values))]["parameters"]["nWheels"]
    simulations, notes = plan(names_by_group, values, args.one_per_group)
    print(f"validate_fmu: {len(values)} cases, {len(simulations)} simulations of {args.fmu.name}, "
          f"nWheels = {wheels}", flush=True)
    for note in notes:
        print(f"  note: {note}", flush=True)

    outputs, raw = {}, {}
    start = time.monotonic()
    for i, (group, cases) in enumerate(simulations, start=1):
        names = [c["case"] for c in cases]
        print(f"  [{i}/{len(simulations)}] {group}: {', '.join(names)} ...", end="", flush=True)
        t0 = time.monotonic()
        result, warnings, log = simulate(args.fmu, cases)
        print(f" {time.monotonic() - t0:.1f} s", flush=True)
        for line in log:
            print(f"    fmu {line}", flush=True)
        for w in warnings:
            print(f"  warning: {w}", flush=True)
        for case in cases:
            raw[case["case"]] = result[case["case"]]
            outputs[case["case"]] = contact_outputs(case, result[case["case"]])
    write_json(args.out, outputs)
    write_json(args.out.with_name("fmu_raw_outputs.json"), raw)
    print(f"validate_fmu: {len(outputs)} cases in {time.monotonic() - start:.1f} s -> {args.out}", flush=True)

