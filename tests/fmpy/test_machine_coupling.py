"""GrindingContact.fmu in a machine-tool simulation: the SurfaceGrinder FMU (pythonfmu, built
here from machine/SurfaceGrinder.py) and GrindingContact coupled by machine/OspSystemStructure.xml,
run by libcosim and by the fmpy master (docs/MACHINE.md)."""

import os
import pathlib
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import FMU_PATH, ROOT, Log, Model, skip_or_fail
from grinding_contact.driver import FMI_FATAL

sys.path.insert(0, str(ROOT / "machine"))
import analysis  # noqa: E402
import cosim  # noqa: E402

EXTRA = ("machine.machineDeflection", "machine.contactApproach", "machine.tablePosition", "machine.passNumber",
         "contact.lc", "contact.deltaMax", "contact.Gdyn")


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    if not FMU_PATH.is_file():
        pytest.fail(f"{FMU_PATH} not found: run scripts/test-fmu (it packs the FMU first)")
    structure = cosim.read_structure(cosim.lay_out(tmp_path_factory.mktemp("machine"), FMU_PATH))
    variables = cosim.check_structure(structure)
    value = lambda name: cosim.parameter(structure, variables, "machine", name)
    return structure, variables, value


@pytest.fixture(scope="module")
def runs(system):
    structure, variables, _ = system
    stop = cosim.program_duration(structure, variables)
    return cosim.run_libcosim(structure, stop, EXTRA), cosim.run_fmpy(structure, stop, EXTRA)


@pytest.fixture(scope="module")
def pass_table(system, runs):
    _, _, value = system
    return analysis.passes(runs[0], value("workpieceLength"))


def force_model(value):
    return analysis.ForceModel(value("specificEnergy"), value("frictionCoefficient"), value("cuttingSpeed"),
                               value("workSpeed"))


def machine_log():
    """A Log for the machine FMU (pythonfmu passes no category: the driver's Log keeps "")."""
    return Log()


def structure_with(system, tmp_path, old, new):
    """The example's structure file with one text replaced, beside the same FMUs."""
    structure = system[0]
    text = structure.path.read_text()
    assert old in text, f"{old!r} not in {structure.path}"
    path = structure.path.parent / f"{tmp_path.name}.xml"
    path.write_text(text.replace(old, new))
    return cosim.read_structure(path)


def test_libcosim_and_fmpy_masters_give_the_same_time_series(runs):
    libcosim, fmpy = runs
    np.testing.assert_allclose(libcosim.time, fmpy.time, rtol=0, atol=1e-12)  # libcosim counts ns
    assert libcosim["machine.Fn"].max() > 10e3, "the pass never loaded the contact: nothing was compared"
    for name in libcosim.values:
        scale = max(np.abs(libcosim[name]).max(), 1e-300)
        difference = np.abs(libcosim[name] - fmpy[name]).max()
        assert difference <= 1e-12 * scale, f"{name}: libcosim and fmpy differ by {difference} (scale {scale})"


def test_spark_out_force_decays_per_pass_as_machine_and_contact_springs_in_series(system, pass_table):
    _, _, value = system
    k_m, k_g = value("machineStiffness"), force_model(value).grinding_stiffness
    spark_out = [p for p in pass_table if p.number >= value("infeedPasses") - 1 and p.normal_force > 1e3]
    assert len(spark_out) >= 5, f"only {len(spark_out)} passes above 1 N/mm from the last infeed pass on"
    for previous, this in zip(spark_out, spark_out[1:]):
        measured = this.normal_force / previous.normal_force
        predicted = analysis.spark_out_ratio(previous, this, k_m, k_g)
        assert measured < 0.9, f"pass {this.number}: F_n' fell only by the factor {measured}"
        assert abs(measured / predicted - 1) < 0.05, (
            f"pass {this.number}: F_n'(n)/F_n'(n-1) = {measured:.4f}, springs in series (M6) give {predicted:.4f}")


def test_machine_approach_uses_the_contact_stiffness_of_the_previous_step(runs):
    series = runs[0]
    force = series["machine.Fn"]
    used = np.concatenate([[0.0], series["contact.contactStiffness"][:-1]])
    loaded = (force > 0) & (used > 0)
    assert loaded.sum() > 1000
    np.testing.assert_allclose(series["machine.contactApproach"][loaded], force[loaded] / used[loaded], rtol=1e-12)


def test_steady_pass_equals_grinding_contact_alone_at_the_same_loads(system, runs, pass_table):
    structure, _, value = system
    series = runs[0]
    steady = next(p for p in pass_table if p.number == value("infeedPasses") - 1)
    # The infeed passes, springs in series (docs/MACHINE.md M6, M7): pass p meets the stock
    # s_p (its infeed plus what the last pass left in the deflections), cuts d_p = s_p (1 - r_p)
    # and leaves r_p s_p, r_p = K_g / (K_g + k_e) with the pass's own contact compliance. So
    # the last infeed pass is short of a by about a r^n with a constant compliance. The DEM's
    # compliance moves by +-15% from pass to pass (grits enter and leave the contact), so a
    # pass cuts up to a few percent more or less than a: passes 4-13 cut 8.8-10.1 um here, and
    # a change of the contact model at the rounding level (the factorisation's ordering) moved
    # pass 13 from 9.85 to 10.04 um. The check is the prediction pass by pass, not a_e < a.
    a, k_g = value("infeedDepth"), force_model(value).grinding_stiffness
    k_m = value("machineStiffness")
    stock, predicted = a, None
    for p in sorted((p for p in pass_table if p.number < value("infeedPasses")), key=lambda p: p.number):
        r = analysis.spark_out_ratio_constant(1 / p.contact_compliance, k_m, k_g)
        predicted = stock * (1 - r)
        stock = r * stock + a
    assert len([p for p in pass_table if p.number < value("infeedPasses")]) == value("infeedPasses")
    assert abs(steady.depth / a - 1) < 0.05
    # Measured: 1.00386e-5 m against 1.00530e-5 m predicted (0.14%), infeed 1e-5 m.
    assert steady.depth == pytest.approx(predicted, rel=0.005)
    # A consistency check, not a result: the machine model sets F_n' = K_g a_e by construction
    # (docs/MACHINE.md M2), so this only checks that the pass table reads the series it was
    # computed from. The checks against something independent are the depth against the
    # springs-in-series prediction above and the contact's outputs against a run alone below.
    assert steady.normal_force == pytest.approx(k_g * steady.depth, rel=1e-9), "pass table inconsistent"
    assert steady.deflection == pytest.approx(steady.normal_force / value("machineStiffness"), rel=0.01)

    k = steady.steps[len(steady.steps) // 2]  # the contact's outputs at k answer the loads of k - 1
    loads = {"Fn": series["machine.Fn"][k - 1], "Ft": series["machine.Ft"][k - 1], "a": series["machine.ae"][k - 1]}
    model = Model(FMU_PATH)
    alone = model.new("alone")
    parameters = {name: v for name, (_, v) in structure.simulators["contact"].initial_values.items()}
    assert parameters["useMachineStiffness"] is False
    model.initialise(alone, parameters=parameters, loads=loads)
    outputs = model.get(alone, ["lc", "deltaMax", "contactStiffness", "Gdyn", "ae"])
    alone.terminate()
    alone.freeInstance()
    assert outputs["ae"] == loads["a"]
    for name in ("lc", "deltaMax", "contactStiffness", "Gdyn"):
        assert series[f"contact.{name}"][k] == pytest.approx(outputs[name], rel=1e-12), name


def test_force_model_defaults_are_the_fit_to_the_papers_a46i8v_medium_cases(system):
    _, _, value = system
    fit = analysis.force_model_from_cases("A46I8V", "M")
    assert value("specificEnergy") == pytest.approx(fit.specific_energy, rel=1e-4)
    assert value("frictionCoefficient") == pytest.approx(fit.friction_coefficient, rel=1e-12)
    # Eq. 24's k_m, as data/process.csv gives it (N/(mm um) -> N/m^2).
    row = next(line for line in (ROOT / "data" / "process.csv").read_text().splitlines() if ",k_m," in line)
    assert value("machineStiffness") == pytest.approx(float(row.split(",")[2]) * 1e9, rel=1e-12)
    # The speeds the machine's force model uses are the contact's own defaults.
    contact = Model(FMU_PATH).variables
    assert value("cuttingSpeed") == float(contact["v_s"].start)
    assert value("workSpeed") == float(contact["v_w"].start)


def test_unit_mismatch_is_refused_naming_both_units(system, tmp_path):
    bad = structure_with(system, tmp_path, '<Variable simulator="machine" name="Fn"/>',
                         '<Variable simulator="machine" name="machineDeflection"/>')
    with pytest.raises(cosim.StructureError, match=r"machine\.machineDeflection -> contact\.Fn: unit 'm' feeds unit 'N/m'"):
        cosim.run_libcosim(bad, 0.01)
    with pytest.raises(cosim.StructureError, match="unit 'm' feeds unit 'N/m'"):
        cosim.run_fmpy(bad, 0.01)


def test_unset_input_is_refused(system, tmp_path):
    bad = structure_with(system, tmp_path, '<Variable simulator="contact" name="a"/>',
                         '<Variable simulator="contact" name="lg"/>')
    with pytest.raises(cosim.StructureError) as refused:
        cosim.check_structure(bad)
    message = str(refused.value)
    assert "input contact.a (Real, unit 'm') is unset: connect an output to it or give it an InitialValue" in message
    assert "machine.ae -> contact.lg: the target has causality 'output', must be 'input'" in message


def test_unknown_variable_is_refused(system, tmp_path):
    bad = structure_with(system, tmp_path, 'name="contactStiffness"/>\n      <Variable simulator="machine"',
                         'name="contactStifness"/>\n      <Variable simulator="machine"')
    with pytest.raises(cosim.StructureError, match="source of contact.contactStifness: 'contact' has no variable 'contactStifness'"):
        cosim.check_structure(bad)


def test_machine_refuses_a_parameter_out_of_range_naming_it(system):
    structure = system[0]
    model = Model(structure.simulators["machine"].source)
    log = machine_log()
    machine = model.new("machine", log=log, logging_on=True)
    machine.setupExperiment(startTime=0.0)
    model.set(machine, {"wheelheadMass": -1.0})
    machine.enterInitializationMode()
    with pytest.raises(FMICallException) as refused:
        machine.exitInitializationMode()
    assert refused.value.status == FMI_FATAL  # pythonfmu answers any Python exception so
    assert "wheelheadMass = -1.0: must be finite and > 0" in log.text()
    machine.freeInstance()  # does nothing after fmi2Fatal (driver.FMU2Instance; the next test)


# A child process that drives the machine as the test above does, holding a reference to the
# slave's log queue (pythonfmu's pMessages_) so that nothing is freed whatever the driver does,
# and prints its reference count after the refusal and after terminate() and freeInstance().
REFUSED_MACHINE = """
import gc, json, os, sys
from grinding_contact.driver import Model
model = Model(sys.argv[1])
machine = model.new("machine")
cls = sys.modules["SurfaceGrinder"].SurfaceGrinder
queue = next(o for o in gc.get_objects() if type(o) is cls).log_queue
machine.setupExperiment(startTime=0.0)
model.set(machine, {"wheelheadMass": -1.0})
machine.enterInitializationMode()
out = {}
try:
    machine.exitInitializationMode()
except Exception as e:
    out["status"] = getattr(e, "status", repr(e))
out["after the refusal"] = sys.getrefcount(queue)
machine.terminate()
machine.freeInstance()
out["after terminate and freeInstance"] = sys.getrefcount(queue)
try:
    model.new("again")
    out["a new instance"] = "instantiated"
except Exception as e:
    out["a new instance"] = type(e).__name__
print(json.dumps(out), flush=True)
os._exit(0)  # the queue is held, nothing to tear down: the counts are the result
"""


def test_after_the_machines_fmi2Fatal_the_driver_frees_nothing_so_pythonfmu_releases_nothing_twice(system):
    """pythonfmu 0.7.0 releases the slave's Python objects when it returns fmi2Fatal
    (handle_py_exception) and again in fmi2FreeInstance: a host that freed the refused machine
    freed its log queue while the slave still held it, and the garbage collector crashed on it
    later in the same process (tests/fmpy in one pytest process, docs/ROBUSTNESS.md). FMI 2.0
    allows no call after fmi2Fatal; the driver (FMU2Instance) makes none, so the count of the
    queue stays where the refusal left it. With the driver of before (fmpy's FMU2Slave) it fell
    by one in fmi2FreeInstance (sys.getrefcount 3 -> 2, with the same two holders: the slave
    and the child) and a new instance was made."""
    import json
    import subprocess

    fmu = system[0].simulators["machine"].source
    run = subprocess.run([sys.executable, "-c", REFUSED_MACHINE, str(fmu)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    out = json.loads(run.stdout.splitlines()[-1])
    assert out["status"] == FMI_FATAL, out
    assert out["after terminate and freeInstance"] == out["after the refusal"], out
    assert out["a new instance"] == "AbandonedInstance", out


def test_machine_refuses_a_step_that_is_not_a_whole_number_of_internal_steps(system):
    structure = system[0]
    model = Model(structure.simulators["machine"].source)
    log = machine_log()
    machine = model.new("machine", log=log, logging_on=True)
    machine.setupExperiment(startTime=0.0)
    machine.enterInitializationMode()
    machine.exitInitializationMode()
    machine.doStep(0.0, 5e-4)  # 10 internal steps: accepted
    with pytest.raises(Exception):
        machine.doStep(5e-4, 3.3e-4)
    assert "step size 0.00033 s: must be a whole multiple (>= 1) of internalStep = 5e-05 s" in log.text()
    machine.freeInstance()


def test_machine_fmu_runs_in_a_c_host_with_libpython_preloaded(system, tmp_path):
    """Another importer than fmpy or libcosim: a C host with no Python of its own. The pythonfmu
    binary calls the Python C API of the process, so the host must load libpython first. In
    the first pass at mid-workpiece F_n' = a / (1/K_g + 1/k_m + 1/k_c) (docs/MACHINE.md M3)."""
    import shutil
    import subprocess
    import sysconfig
    import zipfile

    from fmpy import read_model_description

    libdir = pathlib.Path(sysconfig.get_config_var("LIBDIR"))
    names = [sysconfig.get_config_var(n) for n in ("INSTSONAME", "LDLIBRARY") if sysconfig.get_config_var(n)]
    libpython = next((libdir / n for n in names if (libdir / n).is_file()), libdir / names[0])
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not libpython.is_file():
        skip_or_fail(f"this Python has no shared libpython ({libpython}) to preload")
    if shutil.which("gcc") is None:
        skip_or_fail("no gcc to build the C host")
    structure, _, value = system
    fmu = structure.simulators["machine"].source
    unzipped = tmp_path / "fmu"
    zipfile.ZipFile(fmu).extractall(unzipped)
    description = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    host = tmp_path / "c_host"
    subprocess.run(["gcc", "-O1", "-o", str(host), str(ROOT / "tests" / "fmpy" / "c_host.c"), "-ldl"], check=True)
    binary = unzipped / "binaries" / "linux64" / "SurfaceGrinder.so"
    k_c = 1.2e9
    args = [str(host), str(binary), description.guid, (unzipped / "resources").as_uri(), str(vr["Fn"]),
            str(vr["contactStiffness"]), repr(k_c)]
    without = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert without.returncode != 0 and "undefined symbol" in without.stdout, without.stdout + without.stderr
    run = subprocess.run(args, capture_output=True, text=True, timeout=60, env={**os.environ, "LD_PRELOAD": str(libpython)})
    assert run.returncode == 0, run.stdout + run.stderr
    force = float(run.stdout.split("Fn ")[-1])
    k_g = force_model(value).grinding_stiffness
    expected = value("infeedDepth") / (1 / k_g + 1 / value("machineStiffness") + 1 / k_c)
    assert force == pytest.approx(expected, rel=0.005)


MACHINE_ALONE = """<?xml version="1.0" encoding="UTF-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.0005</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="machine" source="SurfaceGrinder.fmu">
      <InitialValues>
        <InitialValue variable="contactStiffness"><Real value="{k_c!r}"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
</OspSystemStructure>
"""


def test_spark_in_and_spark_out_with_a_constant_contact_stiffness_are_geometric_with_ratio_m7(system):
    """The machine alone with k_c fixed (an InitialValue instead of the connection): every
    spark-out pass keeps the same fraction q = K_g/(K_g + k_e) of the force (M7), and the
    spark-in approaches a_e = a with the same q (M3, M4)."""
    structure, _, value = system
    k_c = 1.2e9
    path = structure.path.parent / "machine_alone.xml"
    path.write_text(MACHINE_ALONE.format(k_c=k_c))
    extra = ("machine.Fn", "machine.ae", "machine.machineDeflection", "machine.tablePosition", "machine.passNumber")
    # In the pytest process again: the heap damage that moved these runs to a child process
    # on 2026-12-16 was the refusal test's fmi2FreeInstance after pythonfmu's fmi2Fatal, not
    # these runs (docs/ROBUSTNESS.md).
    alone = cosim.read_structure(path)
    variables = cosim.check_structure(alone)
    stop = cosim.program_duration(alone, variables)
    series = cosim.run_libcosim(alone, stop, extra)
    assert np.array_equal(series["machine.Fn"], cosim.run_fmpy(alone, stop, extra)["machine.Fn"])
    k_m, k_g, a = value("machineStiffness"), force_model(value).grinding_stiffness, value("infeedDepth")
    q = analysis.spark_out_ratio_constant(k_c, k_m, k_g)
    length = value("workpieceLength")
    middle = lambda p: np.where((series["machine.passNumber"] == p) & (np.abs(series["machine.tablePosition"] - length / 2) < length / 4))[0]
    force = [series["machine.Fn"][middle(p)].mean() for p in range(int(series["machine.passNumber"].max()))]
    spark_out = value("infeedPasses")
    # As in the coupled run: five passes from the last infeed pass on, four ratios to check.
    assert len(force) - spark_out >= 4, f"only {len(force) - spark_out} spark-out passes after the last infeed pass"
    for n in range(spark_out, len(force)):
        assert force[n] / force[n - 1] == pytest.approx(q, rel=0.01), f"spark-out pass {n}"
    # Spark-in: the shortfall a - a_e shrinks by q per pass, from a q in the first pass.
    depth = [series["machine.ae"][middle(p)].mean() for p in range(spark_out)]
    for n in range(4):
        assert a - depth[n] == pytest.approx(a * q ** (n + 1), rel=0.02), f"spark-in pass {n}"
    assert force[spark_out - 1] == pytest.approx(k_g * a * (1 - q ** spark_out), rel=0.001)  # -> K_g a (M5)
