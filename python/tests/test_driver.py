"""The FMU driver sets and reads variables by name, with the types, value references and
enumeration items of the model description alone (no FMU: a recording stand-in for the
instance)."""

import ctypes
import pathlib

import pytest
from fmpy.fmi1 import FMICallException

from grinding_contact.driver import FMI_ERROR, FMI_FATAL, FMI_OK, AbandonedInstance, FMU2Instance, Log, Model

DESCRIPTION = pathlib.Path(__file__).parent / "data" / "modelDescription.xml"


class RecordingInstance:
    """Stands in for fmpy's FMU2Slave: records every fmi2Set call, answers fmi2Get from it."""

    def __init__(self):
        self.calls = []
        self.held = {}

    def _set(self, kind):
        def call(vrs, values):
            self.calls.append((kind, list(vrs), list(values)))
            self.held.update(zip(vrs, values))
        return call

    def _get(self, kind):
        return lambda vrs: [self.held[vr] for vr in vrs]

    def __getattr__(self, name):
        if name.startswith("set"):
            return self._set(name[3:])
        if name.startswith("get"):
            return self._get(name[3:])
        raise AttributeError(name)


@pytest.fixture()
def model():
    return Model(DESCRIPTION)


def test_each_variable_is_set_with_its_own_type_and_value_reference_in_the_given_order(model):
    slave = RecordingInstance()
    model.set(slave, {"nWheels": 2.0, "Fn": 9300, "wheel": "A60K7V", "useMachineStiffness": "true", "solver": 2})
    assert slave.calls == [("Integer", [1070], [2]), ("Real", [1], [9300.0]), ("String", [1000], ["A60K7V"]),
                           ("Boolean", [1043], [True]), ("Integer", [1060], [2])]
    assert type(slave.calls[1][2][0]) is float


def test_an_enumeration_is_set_by_its_item_name_from_the_model_description(model):
    """responseMode is not in the driver anywhere: its items come from the description."""
    slave = RecordingInstance()
    model.set(slave, {"responseMode": "map", "solver": "explicit"})
    assert slave.calls == [("Integer", [1080], [2]), ("Integer", [1060], [2])]
    with pytest.raises(ValueError, match="responseMode = 'table': allowed one of exact, map"):
        model.set(slave, {"responseMode": "table"})


def test_an_unknown_name_is_refused_with_the_closest_names(model):
    with pytest.raises(KeyError, match=r"no variable 'Fnn' \(did you mean Fn"):
        model.set(RecordingInstance(), {"Fnn": 1.0})


def test_values_read_back_by_name_in_their_python_types(model):
    slave = RecordingInstance()
    slave.held.update({10: 1.5e-3, 23: 2e-5, 26: 1, 1000: b"A46I8V", 1060: 2})
    assert model.get(slave) == {"lc": 1.5e-3, "lcStd": 2e-5, "converged": True}
    assert model.get(slave, ["wheel", "solver"]) == {"wheel": "A46I8V", "solver": 2}


def test_the_causalities_and_units_come_from_the_description(model):
    assert model.inputs == ["Fn", "Ft", "a"]
    assert model.outputs == ["lc", "lcStd", "converged"]
    assert "responseMode" in model.parameters and model.settable[:3] == ["Fn", "Ft", "a"]
    assert (model.unit("Fn"), model.unit("nWheels")) == ("N/m", "")
    assert model.enumeration_items("responseMode") == {"exact": 1, "map": 2}


def test_the_log_decodes_every_message_and_a_missing_category():
    log = Log()
    log._log(None, b"instance", 3, None, b"fmi2SetReal: Fn = -1")
    log._log(None, b"instance", 0, b"logSolver", b"built")
    assert log.records == [(3, "", "fmi2SetReal: Fn = -1"), (0, "logSolver", "built")]
    assert log.categories() == {"", "logSolver"}
    seen = []
    Log(lambda *message: seen.append(message))._log(None, b"sweep-1", 1, b"logStatusWarning", b"not converged")
    assert seen == [("sweep-1", 1, "logStatusWarning", "not converged")]


class FmuFunction:
    """A C function of the FMU as fmpy's _call sees it: records its name, returns `status`."""

    restype = ctypes.c_int
    argnames = argtypes = ()

    def __init__(self, calls, name, status):
        self.calls, self.name, self.status = calls, name, status

    def __call__(self, *args):
        self.calls.append(self.name)
        return self.status


def instance_of(model, statuses):
    """An FMU2Instance of `model` whose FMI functions answer `statuses` ({name: status},
    fmi2OK otherwise): no library is loaded, fmi2FreeInstance's unloading is skipped."""
    calls = []
    instance = FMU2Instance.__new__(FMU2Instance)
    instance._fatal_model = model
    instance._functions = {name: FmuFunction(calls, name, statuses.get(name, FMI_OK))
                           for name in ("fmi2ExitInitializationMode", "fmi2DoStep", "fmi2Terminate", "fmi2FreeInstance")}
    instance.fmiCallLogger, instance.component, instance.instanceName = None, None, "machine"
    instance.freeLibrary = lambda: calls.append("freeLibrary")
    return instance, calls


def test_after_fmi2Fatal_the_driver_calls_no_function_of_any_instance_of_the_fmu(model):
    """FMI 2.0: after fmi2Fatal no function of any instance of the FMU may be called. The
    pythonfmu machine FMU releases its Python objects when it returns fmi2Fatal and again in
    fmi2FreeInstance: freeing the instance after the fatal status damaged the host's heap
    (docs/ROBUSTNESS.md). terminate() and freeInstance() call nothing after it, any other call
    raises, and so does a new instance of the model."""
    machine, calls = instance_of(model, {"fmi2ExitInitializationMode": FMI_FATAL})
    sibling, sibling_calls = instance_of(model, {})
    with pytest.raises(FMICallException) as refused:
        machine.exitInitializationMode()
    assert refused.value.status == FMI_FATAL and model.fatal is refused.value
    machine.terminate()
    machine.freeInstance()
    sibling.terminate()
    sibling.freeInstance()
    assert calls == ["fmi2ExitInitializationMode"] and sibling_calls == []
    with pytest.raises(AbandonedInstance, match="fmi2DoStep not called: fmi2ExitInitializationMode of instance "
                                                "'machine' returned fmi2Fatal"):
        machine.doStep(0.0, 1.0)
    with pytest.raises(AbandonedInstance):
        model.new("again")


def test_an_error_status_leaves_the_instance_to_be_terminated_and_freed(model):
    machine, calls = instance_of(model, {"fmi2DoStep": FMI_ERROR})
    with pytest.raises(FMICallException):
        machine.doStep(0.0, 1.0)
    machine.terminate()
    machine.freeInstance()
    assert model.fatal is None
    assert calls == ["fmi2DoStep", "fmi2Terminate", "fmi2FreeInstance", "freeLibrary"]
