"""The FMU driver sets and reads variables by name, with the types, value references and
enumeration items of the model description alone (no FMU: a recording stand-in for the
instance)."""

import pathlib

import pytest

from grinding_contact.driver import Log, Model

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
                           ("Boolean", [1071], [True]), ("Integer", [1060], [2])]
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
