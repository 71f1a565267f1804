"""Shared fixtures of the fmpy tests of GrindingContact.fmu.

The FMU is the one scripts/test-fmu packs (or $GRINDING_CONTACT_FMU). Initialisation is the
expensive call (the real model builds its wheels there), so the tests share one reference run
and set nWheels = 1 wherever the ensemble is not the point.
"""

import os
import pathlib

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_PATH = pathlib.Path(os.environ.get("GRINDING_CONTACT_FMU", ROOT / "target" / "fmu" / "GrindingContact.fmu"))

# Loads of the validation cases A46I8V-M-10 (the library default) and A46I8V-M-20
# (data/validation_cases.csv), SI.
LOADS_M10 = {"Fn": 9.3e3, "Ft": 9.3e3 * 0.55, "a": 10e-6}
LOADS_M20 = {"Fn": 16.4e3, "Ft": 16.4e3 * 0.5, "a": 20e-6}
# The ensemble is not the point of most tests: one wheel keeps initialisation short.
TEST_PARAMETERS = {"nWheels": 1}



def target_dir():
    """Cargo's target directory: $CARGO_TARGET_DIR (relative to the working directory, as
    cargo reads it) or target/ at the repository root."""
    env = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(env).resolve() if env else ROOT / "target"


FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR = 0, 1, 2, 3


def skip_or_fail(reason):
    """A test that cannot run here (a tool or library missing) fails, so that CI never counts
    it as a pass; GC_ALLOW_SKIPS=1 makes it a skip instead, for a machine that is meant to
    lack it."""
    if os.environ.get("GC_ALLOW_SKIPS") == "1":
        pytest.skip(f"{reason} (GC_ALLOW_SKIPS=1)")
    pytest.fail(f"{reason}: install it, or set GC_ALLOW_SKIPS=1 to skip this test")


class Log:
    """A host logger that records (status, category, message) of every call."""

    def __init__(self):
        self.records = []
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.logger = self._logger

    def _log(self, environment, instance_name, status, category, message):
        self.records.append((status, category.decode(), message.decode()))

    def categories(self):
        return {c for _, c, _ in self.records}

    def text(self):
        return "\n".join(m for _, _, m in self.records)

    def clear(self):
        self.records.clear()


class Model:
    """The model description, the extracted FMU and helpers to drive instances of it."""

    def __init__(self, path, unzipdir=None):
        """`unzipdir`: an extracted copy to load the library from (default: extract `path`)."""
        self.path = path
        self.description = read_model_description(str(path))
        self.unzipdir = unzipdir or extract(str(path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.outputs = [v.name for v in self.description.modelVariables if v.causality == "output"]

    def vr(self, name):
        return self.variables[name].valueReference

    def new(self, name="instance", log=None, logging_on=False):
        slave = FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate(callbacks=log.callbacks if log else None, loggingOn=logging_on)
        return slave

    def set(self, slave, values):
        for name, value in values.items():
            v = self.variables[name]
            vr = [v.valueReference]
            if v.type == "Real":
                slave.setReal(vr, [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                slave.setInteger(vr, [int(value)])
            elif v.type == "Boolean":
                slave.setBoolean(vr, [bool(value)])
            else:
                slave.setString(vr, [str(value)])

    def get(self, slave, names=None):
        out = {}
        for name in names or self.outputs:
            v = self.variables[name]
            vr = [v.valueReference]
            if v.type == "Real":
                out[name] = slave.getReal(vr)[0]
            elif v.type in ("Integer", "Enumeration"):
                out[name] = slave.getInteger(vr)[0]
            elif v.type == "Boolean":
                out[name] = bool(slave.getBoolean(vr)[0])
            else:
                out[name] = slave.getString(vr)[0].decode()
        return out

    def initialise(self, slave, parameters=TEST_PARAMETERS, loads=LOADS_M10, start_time=0.0):
        slave.setupExperiment(startTime=start_time)
        self.set(slave, parameters)
        self.set(slave, loads)
        slave.enterInitializationMode()
        slave.exitInitializationMode()


@pytest.fixture(scope="session")
def model():
    if not FMU_PATH.is_file():
        pytest.fail(f"{FMU_PATH} not found: run scripts/test-fmu (it packs the FMU first)")
    return Model(FMU_PATH)


@pytest.fixture(scope="session")
def reference(model):
    """One instance, one initialisation: the outputs for M-10 at t = 0 and for M-20 after one
    step; every multi-instance, state and simulate_fmu test compares against these."""
    return m10_then_m20(model, model.new("reference"))


def m10_then_m20(model, slave, parameters=TEST_PARAMETERS):
    """Initialises `slave` with M-10, steps once to the M-20 loads, frees it; the outputs."""
    model.initialise(slave, parameters)
    at_start = model.get(slave)
    model.set(slave, LOADS_M20)
    slave.doStep(0.0, 1.0)
    after_step = model.get(slave)
    slave.terminate()
    slave.freeInstance()
    return {"M10": at_start, "M20": after_step}
