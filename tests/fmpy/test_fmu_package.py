"""The packed FMU: what fmpy validate says, what the archive and the binary contain, the
metadata hosts read (generation date and tool, default experiment, icon, documentation) and
the packager's answers to bad input."""

import datetime
import os
import pathlib
import re
import shutil
import struct
import subprocess
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from conftest import ROOT, skip_or_fail, target_dir

FMI2_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


def test_fmpy_validate_finds_no_problem(model):
    assert validate_fmu(str(model.path)) == []


def test_archive_holds_description_binary_resources_and_documentation_with_forward_slashes(model):
    with zipfile.ZipFile(model.path) as z:
        names = z.namelist()
        infos = z.infolist()
    assert "modelDescription.xml" in names
    assert "binaries/linux64/GrindingContact.so" in names
    assert "documentation/index.html" in names
    assert any(n.startswith("resources/") and n.endswith(".csv") for n in names)
    assert all("\\" not in n for n in names)
    # No symbolic links (S_IFLNK in the upper 16 bits of external_attr).
    assert all((i.external_attr >> 16) & 0o170000 != 0o120000 for i in infos)


def test_documentation_lists_every_variable_with_its_unit(model):
    with zipfile.ZipFile(model.path) as z:
        html = z.read("documentation/index.html").decode()
    for v in model.description.modelVariables:
        assert f"<td>{v.name}</td>" in html, v.name
    assert "<h2>Validation</h2>" in html
    assert "N/mm" in html and "um" in html


def test_capability_flags_and_log_categories_are_declared(model):
    cs = model.description.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canNotUseMemoryManagementFunctions
    categories = {c.name for c in model.description.logCategories}
    assert {"logEvents", "logSolver", "logStatusWarning", "logStatusError"} <= categories


def test_variables_of_the_contract_are_declared_with_their_types(model):
    v = model.variables
    for name in ["Fn", "Ft", "a"]:
        assert v[name].causality == "input" and v[name].type == "Real"
    for name in ["lc", "lg", "ae", "deltaMax", "deflectionMax", "deflectionMean", "NcMean", "Gdyn",
                 "fGritMean", "fGritMax", "pApparent", "contactStiffness", "lcStd", "deltaMaxStd",
                 "forceResidual"]:
        assert v[name].causality == "output" and v[name].type == "Real", name
    assert v["Nc"].type == "Integer" and v["converged"].type == "Boolean"
    pressures = [n for n in v if re.fullmatch(r"pressure\[\d+\]", n)]
    assert pressures, "the model description declares no pressure[i] output"
    for name in pressures:
        assert v[name].causality == "output", name
        assert v[name.replace("pressure", "pressureZ")].variability == "constant", name
    assert v["wheel"].type == "String" and v["wheel"].start == "A46I8V"
    assert v["solver"].type == "Enumeration"
    assert v["nWheels"].type == "Integer" and v["seed"].type == "Integer"
    assert v["useMachineStiffness"].type == "Boolean"
    assert v["Fn"].displayUnit == "N/mm" and v["a"].displayUnit == "um"


def test_binary_exports_exactly_the_fmi2_functions(model):
    nm = shutil.which("nm")
    if nm is None:
        skip_or_fail("nm (binutils) is not installed")
    so = f"{model.unzipdir}/binaries/linux64/GrindingContact.so"
    out = subprocess.run([nm, "-D", "--defined-only", so], capture_output=True, text=True, check=True).stdout
    symbols = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert symbols == FMI2_FUNCTIONS


def package_fmu(*args, env=None):
    """Runs the release package-fmu (built by scripts/test-fmu) and returns the process."""
    binary = target_dir() / "release" / "package-fmu"
    assert binary.is_file(), f"{binary} not found: scripts/test-fmu builds the workspace first"
    return subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True,
                          env={**os.environ, **(env or {})})


def commit_time():
    """The generationDateAndTime package-fmu writes: $SOURCE_DATE_EPOCH, else HEAD's commit time."""
    seconds = os.environ.get("SOURCE_DATE_EPOCH") or subprocess.run(
        ["git", "-C", str(ROOT), "log", "-1", "--format=%ct"], capture_output=True, text=True, check=True).stdout
    return datetime.datetime.fromtimestamp(int(seconds), datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def crate_version(path):
    return re.search(r'^version = "([^"]+)"', (ROOT / path).read_text(), re.M).group(1)


def test_generation_date_is_the_commit_time_and_the_tool_names_its_version(model):
    md = model.description
    assert md.generationDateAndTime == commit_time()
    version = crate_version("modelDescription/Cargo.toml")
    assert md.generationTool == f"GrindingContact package-fmu (grinding-contact-model-description {version})"
    assert md.version == crate_version("Cargo.toml")


def test_default_experiment_gives_start_stop_step_and_the_models_tolerance(model):
    experiment = model.description.defaultExperiment
    assert (experiment.startTime, experiment.stopTime, experiment.stepSize) == ("0", "1", "1")
    # The tolerance hosts read is the one the model uses, the start of its tolerance parameter
    # (the writer takes the one from the library default, the other through the variable
    # table), and one that parameter accepts, should a host pass it on.
    tolerance = model.variables["tolerance"]
    assert float(experiment.tolerance) == float(tolerance.start)
    assert tolerance.min is not None and tolerance.max is not None, "tolerance needs a declared range"
    assert float(tolerance.min) <= float(experiment.tolerance) <= float(tolerance.max)


def png_size(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_icon_is_the_png_the_projects_plotting_code_draws(model, tmp_path):
    with zipfile.ZipFile(model.path) as z:
        icon = z.read("model.png")
    assert png_size(icon) == (200, 200)
    # grindcontact icon (cli/src/plots.rs) draws the same picture byte for byte.
    drawn = tmp_path / "model.png"
    subprocess.run([str(target_dir() / "release" / "grindcontact"), "icon", str(drawn)], check=True,
                   capture_output=True)
    assert drawn.read_bytes() == icon


def test_documentation_gives_the_generation_and_the_hosts_notes(model):
    with zipfile.ZipFile(model.path) as z:
        html = z.read("documentation/index.html").decode()
    md = model.description
    assert f"Generated {md.generationDateAndTime} by {md.generationTool}." in html
    assert "own time point" in html
    for v in md.modelVariables:
        if v.type == "Enumeration":
            assert f"<code>{v.name}</code>" in html, v.name


def test_packing_is_reproducible_and_the_date_no_part_of_the_guid(model, tmp_path):
    library = pathlib.Path(model.unzipdir) / "binaries" / "linux64" / "GrindingContact.so"
    with zipfile.ZipFile(model.path) as z:
        (tmp_path / "model.png").write_bytes(z.read("model.png"))
    packs = []
    for name in ("a.fmu", "b.fmu"):
        run = package_fmu("--out", tmp_path / name, "--library", library, "--icon", tmp_path / "model.png",
                          env={"SOURCE_DATE_EPOCH": "951782400"})
        assert run.returncode == 0, run.stderr
        packs.append((tmp_path / name).read_bytes())
    assert packs[0] == packs[1]
    description = read_model_description(str(tmp_path / "a.fmu"))
    assert description.generationDateAndTime == "2000-02-29T00:00:00Z"
    assert description.guid == model.description.guid


def test_packager_names_what_is_wrong_with_its_input(tmp_path):
    out = tmp_path / "x.fmu"
    run = package_fmu("--out", out, "--library", tmp_path / "missing.so")
    assert run.returncode != 0 and "--library" in run.stderr and "missing.so" in run.stderr
    run = package_fmu("--out", out, env={"SOURCE_DATE_EPOCH": "yesterday"})
    assert run.returncode != 0 and "SOURCE_DATE_EPOCH = 'yesterday' is no Unix time" in run.stderr
    run = package_fmu("--out", out, "--icon", ROOT / "README.md")
    assert run.returncode != 0 and "not a PNG" in run.stderr
    run = package_fmu("--frobnicate")
    assert run.returncode == 2 and "unknown argument '--frobnicate'" in run.stderr
    assert not out.exists()
