"""The FMU in two real co-simulation masters, DNV's libcosim (libcosimpy, OSP) and Ecos
(ecospy): the validation case A46I8V-M-10 (the FMU's start values, one wheel) at the start,
then one step to the loads of A46I8V-M-20, give fmpy's outputs to the last digit. Each master
runs in a child process (tests/fmpy/masters.py).

libcosim does not support FMI 2.0 Enumerations: it warns once per Enumeration parameter and
leaves it at its start value, the default docs/HOSTS.md documents for OSP users. Any other
warning fails the test, and so does any warning or error in Ecos's log.
"""

import json
import re
import subprocess
import sys

from conftest import LOADS_M10, LOADS_M20, ROOT, TEST_PARAMETERS

MASTERS = ROOT / "tests" / "fmpy" / "masters.py"
ENUMERATION_WARNING = re.compile(
    r"FMI 2\.0 Enumeration variable type not supported, variable with name (\w+) will be ignored")


def run_master(master, model, tmp_path):
    setup = tmp_path / "setup.json"
    setup.write_text(json.dumps({"parameters": TEST_PARAMETERS, "loads_start": LOADS_M10, "loads_step": LOADS_M20}))
    out = tmp_path / f"{master}.json"
    run = subprocess.run([sys.executable, str(MASTERS), master, str(model.path), str(setup), str(out)],
                         capture_output=True, text=True, timeout=600)
    log = run.stdout + run.stderr
    assert run.returncode == 0 and out.is_file(), f"{master} failed (exit {run.returncode}):\n{log[-4000:]}"
    return json.loads(out.read_text()), log


def differences(got, expected):
    """(time, name, master's value, fmpy's value) of every output that differs in value or
    type; an output missing on one side counts too."""
    out = []
    for when in ("M10", "M20"):
        for name in sorted(set(got[when]) | set(expected[when])):
            a, b = got[when].get(name), expected[when].get(name)
            if a != b or type(a) is not type(b):
                out.append((when, name, a, b))
    return out


def test_differences_catch_a_last_digit_change_a_type_change_and_a_missing_output():
    expected = {"M10": {"lc": 0.1, "Nc": 3}, "M20": {"converged": True}}
    assert differences(expected, expected) == []
    assert differences({"M10": {"lc": 0.1 + 2**-56, "Nc": 3}, "M20": {"converged": True}}, expected) != []
    assert differences({"M10": {"lc": 0.1, "Nc": 3.0}, "M20": {"converged": True}}, expected) != []
    assert differences({"M10": {"lc": 0.1}, "M20": {"converged": True}}, expected) != []


def fmpy_outputs(model, reference):
    """fmpy's outputs (the shared reference run), each output in the type its master reads."""
    outputs = [v.name for v in model.description.modelVariables if v.causality == "output"]
    return {when: {n: reference[when][n] for n in outputs} for when in ("M10", "M20")}


def test_libcosim_steps_the_validation_case_to_fmpys_outputs_to_the_last_digit(model, reference, tmp_path):
    got, log = run_master("libcosim", model, tmp_path)
    assert differences(got, fmpy_outputs(model, reference)) == []
    warnings = [line for line in log.splitlines() if "[warning]" in line or "[error]" in line]
    ignored = sorted(m.group(1) for w in warnings if (m := ENUMERATION_WARNING.search(w)))
    enumerations = sorted(v.name for v in model.description.modelVariables if v.type == "Enumeration")
    assert ignored == enumerations, "\n".join(warnings)
    assert len(warnings) == len(enumerations), "\n".join(warnings)


def test_ecos_steps_the_validation_case_to_fmpys_outputs_to_the_last_digit(model, reference, tmp_path):
    got, log = run_master("ecos", model, tmp_path)
    assert differences(got, fmpy_outputs(model, reference)) == []
    # Ecos supports every variable type of the FMU: it has nothing to warn about, and the FMU
    # reports no fmi2Warning or fmi2Error (Ecos logs those at its debug level, which
    # masters.py turns on, and does not stop on them).
    assert not [line for line in log.splitlines() if re.search(r"warn|error", line, re.I)], log
