"""Bad input, illegal call sequences and logging: fmi2Error (or NULL at instantiation) with a
message that names the variable, its value and the allowed range; the process and the
instance survive."""

import math
import pathlib
from ctypes import byref, c_double, c_int, c_uint

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from conftest import FMI_DISCARD, FMI_ERROR, FMI_WARNING, LOADS_M10, LOADS_M20, TEST_PARAMETERS, Log


def raw_slave(model):
    return FMU2Slave(guid=model.description.guid, unzipDirectory=model.unzipdir,
                     modelIdentifier=model.description.coSimulation.modelIdentifier, instanceName="raw")


def instantiate_raw(slave, log, guid, resources, fmu_type=1):
    return slave.fmi2Instantiate(b"raw", fmu_type, guid.encode(), resources.encode(), byref(log.callbacks), 0, 0)


def resources_uri(model):
    return pathlib.Path(model.unzipdir, "resources").as_uri()


def test_wrong_guid_gives_null_and_a_message(model):
    log, slave = Log(), raw_slave(model)
    assert instantiate_raw(slave, log, "{00000000-0000-0000-0000-000000000000}", resources_uri(model)) is None
    assert "fmuGUID" in log.text() and model.description.guid in log.text()
    assert log.records[0][0] == FMI_ERROR
    slave.freeLibrary()


@pytest.mark.parametrize("uri", ["http://example.org/resources", "file://otherhost/resources",
                                 "file:///no/such/directory", "file:///tmp/%zz", "relative/path"])
def test_bad_resource_uri_gives_null_and_a_message(model, uri):
    log, slave = Log(), raw_slave(model)
    assert instantiate_raw(slave, log, model.description.guid, uri) is None
    assert "fmuResourceLocation" in log.text()
    slave.freeLibrary()


def test_resource_uri_forms_with_percent_escapes_are_accepted(model):
    path = pathlib.Path(model.unzipdir, "resources")
    log, slave = Log(), raw_slave(model)
    escaped = str(path)[: -len("resources")] + "%72esources"  # %72 = "r"
    for uri in [path.as_uri(), "file:" + str(path), "file://localhost" + escaped, "file://" + escaped + "/"]:
        c = instantiate_raw(slave, log, model.description.guid, uri)
        assert c is not None, (uri, log.text())
        slave.fmi2FreeInstance(c)
    slave.freeLibrary()


def test_model_exchange_is_refused_with_a_message(model):
    log, slave = Log(), raw_slave(model)
    assert instantiate_raw(slave, log, model.description.guid, resources_uri(model), fmu_type=0) is None
    assert "fmuType" in log.text()
    slave.freeLibrary()


@pytest.fixture(scope="module")
def running(model):
    log = Log()
    slave = model.new("errors", log=log)
    model.initialise(slave)
    yield slave, log, model.get(slave)
    slave.freeInstance()


def expect_error(call, log, *fragments, status=FMI_ERROR):
    log.clear()
    with pytest.raises(FMICallException) as e:
        call()
    assert e.value.status == status
    text = log.text()
    for f in fragments:
        assert f in text, f"{f!r} not in {text!r}"


@pytest.mark.parametrize("name,value,fragments", [
    ("Fn", math.nan, ["Fn = NaN", "allowed"]),
    ("Fn", -1.0, ["Fn = -1", "allowed: 0 <= value"]),
    ("a", -1e-6, ["a = -0.000001", "allowed: 0 <= value"]),
    ("Ft", math.inf, ["Ft = inf", "allowed"]),
])
def test_nan_or_negative_inputs_are_refused_naming_variable_value_and_range(model, running, name, value, fragments):
    slave, log, _ = running
    previous = model.get(slave, [name])
    expect_error(lambda: model.set(slave, {name: value}), log, *fragments)
    assert model.get(slave, [name]) == previous  # the refused value was not applied


def test_a_step_the_model_refuses_keeps_the_previous_state_and_the_instance_usable(model, running, reference):
    slave, log, before = running
    t = slave.getRealStatus(2)
    # a_e = a - Fn / k_m < 0: no balanced state exists.
    model.set(slave, {"a": 1e-6, "Fn": 9.3e3})
    expect_error(lambda: slave.doStep(t, 1.0), log, "fmi2DoStep", "a = 0.000001")
    assert slave.getRealStatus(2) == t and model.get(slave) == before
    model.set(slave, LOADS_M20)
    slave.doStep(t, 1.0)
    assert model.get(slave) == reference["M20"]
    model.set(slave, LOADS_M10)
    slave.doStep(t + 1.0, 1.0)


def test_illegal_calls_get_an_error_and_a_message_and_change_nothing(model, running):
    slave, log, before = running
    t = slave.getRealStatus(2)
    expect_error(lambda: slave.doStep(t, 0.0), log, "communicationStepSize = 0")
    expect_error(lambda: slave.doStep(t, -1.0), log, "communicationStepSize = -1")
    expect_error(lambda: slave.doStep(t - 0.5, 1.0), log, "currentCommunicationPoint")
    expect_error(lambda: model.set(slave, {"nWheels": 2}), log, "nWheels", "fixed parameter")
    expect_error(lambda: model.set(slave, {"lc": 1.0}), log, "lc is an output")
    expect_error(lambda: slave.setReal([999999], [1.0]), log, "unknown value reference 999999")
    expect_error(lambda: slave.enterInitializationMode(), log, "fmi2EnterInitializationMode must not be called")
    expect_error(lambda: slave.fmi2CancelStep(slave.component), log, "fmi2CancelStep must not be called")
    expect_error(lambda: slave.getStatus(0), log, "fmi2Pending", status=FMI_DISCARD)
    assert slave.getRealStatus(2) == t
    assert model.get(slave) == before


def test_step_before_initialisation_is_an_illegal_call(model):
    log = Log()
    slave = model.new("early", log=log)
    expect_error(lambda: slave.doStep(0.0, 1.0), log, "fmi2DoStep must not be called in phase Instantiated")
    expect_error(lambda: model.set(slave, {"solver": 7}), log, "solver = 7", "1 (static)", "2 (explicit)")
    expect_error(lambda: model.set(slave, {"nWheels": 0}), log, "nWheels = 0", "allowed: 1 <= value")
    slave.freeInstance()


def test_unknown_designation_fails_initialisation_with_a_message_and_can_be_corrected(model):
    log = Log()
    slave = model.new("designation", log=log)
    slave.setupExperiment(startTime=0.0)
    model.set(slave, dict(TEST_PARAMETERS, wheel="Q99Z9X"))
    slave.enterInitializationMode()
    expect_error(lambda: slave.exitInitializationMode(), log, "Q99Z9X")
    model.set(slave, {"wheel": "A46I8V"})
    slave.exitInitializationMode()
    slave.freeInstance()


def test_outputs_read_after_a_failed_initialisation_give_its_error_without_building_again(model):
    # Ecos goes on after an fmi2Error of fmi2ExitInitializationMode and reads every output:
    # without the remembered error each read would build the wheels again (seconds each) to
    # fail the same way.
    log = Log()
    slave = model.new("failed", log=log, logging_on=True)
    slave.setupExperiment(startTime=0.0)
    model.set(slave, dict(TEST_PARAMETERS, wheel="Q99Z9X"))
    slave.enterInitializationMode()
    expect_error(lambda: slave.exitInitializationMode(), log, "Q99Z9X")
    lc = model.variables["lc"].valueReference
    for _ in range(3):
        expect_error(lambda: slave.getReal([lc]), log, "Q99Z9X")
        assert "building" not in log.text(), log.text()
    # A corrected parameter builds.
    model.set(slave, {"wheel": "A46I8V"})
    slave.exitInitializationMode()
    assert slave.getReal([lc])[0] > 0.0
    slave.freeInstance()


def test_the_build_logs_each_wheel_under_log_solver_from_the_hosts_thread(model):
    import threading
    log = Log()
    threads = []
    recorded = log._log

    def on_host_thread(*args):
        threads.append(threading.get_ident())
        recorded(*args)

    log._logger = type(log._logger)(on_host_thread)
    log.callbacks.logger = log._logger
    slave = model.new("progress", log=log, logging_on=True)
    slave.setDebugLogging(True, ["logSolver"])
    model.initialise(slave, parameters={"nWheels": 2})
    built = [m for s, c, m in log.records if c == "logSolver" and " built (seed " in m]
    assert len(built) == 2, log.text()
    assert {m.split(" built")[0] for m in built} == {"wheel 1 of 2", "wheel 2 of 2"}
    assert set(threads) == {threading.get_ident()}
    slave.terminate()
    slave.freeInstance()


def test_every_log_category_switches_its_messages_on_and_off(model):
    log = Log()
    slave = model.new("logging", log=log)
    slave.setupExperiment(startTime=0.0, stopTime=0.5)  # steps past 0.5 give a warning
    model.set(slave, TEST_PARAMETERS)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    t = [0.0]

    def provoke():
        # Raw calls (fmpy would raise on the statuses): a step past stopTime (logEvents,
        # logSolver, a warning), a status query without a pending step (a discard), a NaN
        # input (an error).
        raw = slave._functions  # the ctypes functions, without fmpy's status check
        assert raw["fmi2DoStep"](slave.component, t[0], 1.0, 1) == FMI_WARNING
        t[0] += 1.0
        assert raw["fmi2GetStatus"](slave.component, 0, byref(c_int())) == FMI_DISCARD
        assert raw["fmi2SetReal"](slave.component, (c_uint * 1)(model.vr("Fn")), 1, (c_double * 1)(math.nan)) == FMI_ERROR

    expected = {"logEvents": {"logEvents"}, "logSolver": {"logSolver"},
                "logStatusWarning": {"logStatusWarning"}, "logStatusDiscard": {"logStatusDiscard"},
                "logStatusError": {"logStatusError"}, "logStatusFatal": set(),
                "logAll": {"logEvents", "logSolver", "logStatusWarning", "logStatusDiscard", "logStatusError"}}
    declared = [c.name for c in model.description.logCategories]
    assert sorted(declared) == sorted(expected)
    for category in declared:
        slave.setDebugLogging(False, [])
        log.clear()
        provoke()
        assert log.records == [], f"all off, yet {log.records}"
        slave.setDebugLogging(True, [category])
        provoke()
        assert log.categories() == expected[category], category
    slave.setDebugLogging(True, [])
    log.clear()
    provoke()
    assert "Fn = NaN" in log.text()
    expect_error(lambda: slave.setDebugLogging(True, ["logNoSuchCategory"]), log, "logNoSuchCategory")
    # The logger takes a printf format: % is doubled; # is doubled since #r1# names a variable.
    expect_error(lambda: slave.setDebugLogging(True, ["log%s#r1#"]), log, '"log%%s##r1##"')
    slave.freeInstance()


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def test_thousand_instantiate_free_cycles_leave_memory_flat(model):
    log, slave = Log(), raw_slave(model)
    guid, uri = model.description.guid, resources_uri(model)

    def cycles(n):
        for _ in range(n):
            c = instantiate_raw(slave, log, guid, uri)
            assert c is not None
            slave.fmi2FreeInstance(c)

    cycles(100)
    before = rss_bytes()
    cycles(1000)
    grown = rss_bytes() - before
    slave.freeLibrary()
    assert grown < 1 << 20, f"resident memory grew by {grown} bytes over 1000 cycles"
