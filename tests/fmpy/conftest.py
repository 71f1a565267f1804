"""Shared fixtures of the fmpy tests of GrindingContact.fmu.

The FMU is the one scripts/test-fmu packs (or $GRINDING_CONTACT_FMU). Initialisation is the
expensive call (the real model builds its wheels there), so the tests share one reference run
and set nWheels = 1 wherever the ensemble is not the point. Instances are driven through the
package's FMU driver (grinding_contact.driver, python/), as the sweep and the coupling drive
theirs.
"""

import os
import pathlib

import pytest

from grinding_contact import driver, validation
from grinding_contact.driver import FMI_DISCARD, FMI_ERROR, FMI_OK, FMI_WARNING, Log  # noqa: F401
from grinding_contact.paths import FMU_DEFAULT, ROOT, target_dir  # noqa: F401

FMU_PATH = pathlib.Path(os.environ.get("GRINDING_CONTACT_FMU", FMU_DEFAULT))

# Loads of the validation cases A46I8V-M-10 (the library default) and A46I8V-M-20, SI, as
# the case-values tool reads them from data/validation_cases.csv.
LOADS_M10 = validation.case_values("A46I8V-M-10")["inputs"]
LOADS_M20 = validation.case_values("A46I8V-M-20")["inputs"]
# The ensemble is not the point of most tests: one wheel keeps initialisation short.
TEST_PARAMETERS = {"nWheels": 1}


def skip_or_fail(reason):
    """A test that cannot run here (a tool or library missing) fails, so that CI never counts
    it as a pass; GC_ALLOW_SKIPS=1 makes it a skip instead, for a machine that is meant to
    lack it."""
    if os.environ.get("GC_ALLOW_SKIPS") == "1":
        pytest.skip(f"{reason} (GC_ALLOW_SKIPS=1)")
    pytest.fail(f"{reason}: install it, or set GC_ALLOW_SKIPS=1 to skip this test")


class Model(driver.Model):
    """The package's FMU driver, initialising with the tests' defaults: one wheel, case M-10."""

    def initialise(self, slave, parameters=TEST_PARAMETERS, loads=LOADS_M10, start_time=0.0):
        super().initialise(slave, parameters, loads, start_time=start_time)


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
