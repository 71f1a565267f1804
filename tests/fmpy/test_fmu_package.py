"""The packed FMU: what fmpy validate says, what the archive and the binary contain."""

import shutil
import subprocess
import zipfile

import pytest
from fmpy.validation import validate_fmu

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
    for i in range(1, 21):
        assert v[f"pressure[{i}]"].causality == "output"
        assert v[f"pressureZ[{i}]"].variability == "constant"
    assert v["wheel"].type == "String" and v["wheel"].start == "A46I8V"
    assert v["solver"].type == "Enumeration"
    assert v["nWheels"].type == "Integer" and v["seed"].type == "Integer"
    assert v["useMachineStiffness"].type == "Boolean"
    assert v["Fn"].displayUnit == "N/mm" and v["a"].displayUnit == "um"


def test_binary_exports_exactly_the_fmi2_functions(model):
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("nm (binutils) is not installed")
    so = f"{model.unzipdir}/binaries/linux64/GrindingContact.so"
    out = subprocess.run([nm, "-D", "--defined-only", so], capture_output=True, text=True, check=True).stdout
    symbols = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert symbols == FMI2_FUNCTIONS
