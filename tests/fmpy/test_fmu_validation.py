"""The FMU stepped by fmpy's simulate_fmu through validation cases (the way scripts/validate
runs it) gives the library's outputs for the same cases bit for bit, and grindcontact reads
the written outputs back bit for bit. One wheel per case keeps the builds short.

The library side is `grindcontact run --case NAME --wheels 1 --json FILE` (serde_json writes
the shortest text that reads back to the same double, and Python's float() reads it exactly).
"""

import decimal
import functools
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from grinding_contact import validation as validate_fmu

WHEELS = 1


def release_binary(name):
    """The release binary under $CARGO_TARGET_DIR or target/, built first if missing. The
    whole workspace, as scripts/test builds it: cargo unifies the features of the packages it
    builds together (the fmu and cli crates ask for serde_json's float_roundtrip, which
    grindcontact needs to read the FMU outputs back exactly)."""
    path = validate_fmu.target_dir() / "release" / name
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "--workspace"], cwd=ROOT, check=True)
    return path


@functools.cache
def case_values(name):
    binary = release_binary("case-values")
    return validate_fmu.case_values(name, WHEELS, binary=binary)


@functools.cache
def library_outputs(name, tmp_dir):
    binary = release_binary("grindcontact")
    path = tmp_dir / f"{name}.json"
    # The library's own, empty cache: it packs and factors the wheels itself instead of
    # reading what the FMU wrote.
    env = dict(os.environ, GRINDING_CONTACT_CACHE=str(tmp_dir / "library-cache"))
    subprocess.run([str(binary), "run", "--case", name, "--wheels", str(WHEELS), "--json", str(path)],
                   check=True, capture_output=True, env=env)
    return json.loads(path.read_text())


def nearest_integer(x):
    """Rust's f64::round (halves away from zero), exactly."""
    return int(decimal.Decimal(x).quantize(decimal.Decimal(1), rounding=decimal.ROUND_HALF_UP))


def mismatches(values, fmu, library):
    """Every FMU output against the library field it maps to: (name, FMU, library) of those
    that differ in value or type."""
    out = []
    for name, field in values["outputs"].items():
        m = validate_fmu.INDEXED.match(field)
        expected = library[m.group(1)][int(m.group(2))] if m else library[field]
        got = fmu[name]
        if got != expected or type(got) is not type(expected):
            out.append((name, got, expected))
    for name, field in values["integer_outputs"].items():
        if fmu[name] != nearest_integer(library[field]):
            out.append((name, fmu[name], library[field]))
    return out


def run_group(model, group):
    names = [c["case"] for c in validate_fmu.list_cases(release_binary("case-values"))
             if c["group"] == group]
    values = {n: case_values(n) for n in names}
    simulations, notes = validate_fmu.plan({group: names}, values)
    fmu = {}
    for _, cases in simulations:
        result, warnings, _ = validate_fmu.simulate(model.path, cases)
        assert warnings == []
        fmu.update(result)
    return names, values, simulations, notes, fmu


@pytest.fixture(scope="module")
def tmp_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("library")


@pytest.fixture(scope="module")
def group_m(model):
    return run_group(model, "A46I8V-M")


def test_fmu_outputs_of_the_A46I8V_M_cases_equal_the_library_outputs_bit_for_bit(group_m, tmp_dir):
    names, values, _, notes, fmu = group_m
    assert names == ["A46I8V-M-10", "A46I8V-M-20"]
    for name in names:
        assert values[name]["parameters"]["nWheels"] == WHEELS
        # Every output of the FMU is compared: the real and Boolean ones with their field, the
        # Integer ones with the nearest integer of theirs.
        assert set(fmu[name]) == set(values[name]["outputs"]) | set(values[name]["integer_outputs"])
        assert mismatches(values[name], fmu[name], library_outputs(name, tmp_dir)) == [], f"{name} ({notes})"


def test_one_simulation_steps_both_depths_of_cut_when_their_parameters_agree(model, tmp_dir):
    # A46I8V coarse: no h_cu,MAX in the table (Eq. 18 per step), one d_b for both depths, so
    # the -10 and -20 cases share their parameters and one simulate_fmu with the input table
    # steps from one to the other.
    names, values, simulations, _, fmu = run_group(model, "A46I8V-C")
    assert [[c["case"] for c in cases] for _, cases in simulations] == [names]
    assert values[names[0]]["inputs"] != values[names[1]]["inputs"]
    for name in names:
        assert mismatches(values[name], fmu[name], library_outputs(name, tmp_dir)) == [], name


def test_grindcontact_reads_the_written_fmu_outputs_back_bit_for_bit(group_m, tmp_path):
    names, values, _, _, fmu = group_m
    outputs = {n: validate_fmu.contact_outputs(values[n], fmu[n]) for n in names}
    path = tmp_path / "fmu_outputs.json"
    validate_fmu.write_json(path, outputs)
    binary = release_binary("grindcontact")
    rows_path = tmp_path / "rows.json"
    subprocess.run([str(binary), "validate", "--from", str(path), "--wheels", str(WHEELS), "--json", str(rows_path)],
                   check=True, capture_output=True)
    rows = {r["case"]: r for r in json.loads(rows_path.read_text())}
    assert sorted(rows) == names
    for n in names:
        o, r = outputs[n], rows[n]
        # The rows are the outputs times the paper's unit factors, done in f64 on both sides.
        assert (r["l_c_mm"], r["l_c_std_mm"], r["l_g_mm"]) == (
            o["contact_length"] * 1e3, o["contact_length_std"] * 1e3, o["geometric_contact_length"] * 1e3)
        assert (r["a_e_um"], r["delta_max_um"], r["deflection_max_um"]) == (
            o["effective_depth"] * 1e6, o["peak_penetration"] * 1e6, o["deflection_max"] * 1e6)
        assert (r["n_contacts"], r["f_grit_mean_n"], r["f_grit_max_n"], r["residual"], r["converged"]) == (
            o["contacts_mean"], o["force_mean"], o["force_max"], o["residual"], o["converged"])


LATE_LOGGER_CHILD = """
import gc, sys
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from grinding_contact.driver import simulate_logged

fmu, fixed = sys.argv[1], sys.argv[2] == "fixed"
heard = []
logger = lambda component, name, status, category, message: heard.append(message)
arguments = dict(stop_time=1.0, output_interval=1.0, start_values={"nWheels": 1, "h_s": 0.003, "b_s": 0.0015})
if fixed:
    simulate_logged(fmu, logger, **arguments)
else:
    simulate_fmu(fmu, logger=logger, **arguments)
del logger
gc.collect()
during = len(heard)
# A later instance with fmpy's default callbacks, and a refused value: the FMU logs an error.
description = read_model_description(fmu)
slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(fmu), instanceName="later",
                  modelIdentifier=description.coSimulation.modelIdentifier)
slave.instantiate()
fn = next(v.valueReference for v in description.modelVariables if v.name == "Fn")
try:
    slave.setReal([fn], [-1.0])
except Exception:
    pass
slave.freeInstance()
print("messages to the finished simulation's logger:", len(heard) - during, flush=True)
"""


def test_a_logged_simulation_leaves_fmpys_logging_proxy_on_a_live_logger(model, tmp_path):
    """fmpy keeps one process-wide pointer to the logger of the last simulate_fmu(logger=...),
    freed when the call returns: the next instance that logs through fmpy's default callbacks
    called freed memory (the segfault of tests/fmpy in one process). The driver's
    simulate_logged (grinding_contact.driver; the validation run calls it) points it back at
    fmpy's own printLogMessage. Without it ("unfixed") the child crashes or its message
    reaches the finished simulation's logger."""
    script = tmp_path / "late_logger.py"
    script.write_text(LATE_LOGGER_CHILD)
    run = subprocess.run([sys.executable, str(script), str(model.path), "fixed"], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "messages to the finished simulation's logger: 0" in run.stdout, run.stdout
    # fmpy's printLogMessage printed the error: the proxy called a live logger.
    assert "[ERROR] fmi2SetReal: Fn = -1" in run.stdout, run.stdout
