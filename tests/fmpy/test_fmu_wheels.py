"""A user's own wheel: setting only `wheel` (and perhaps `GdynMeasured`) gives that wheel's
per-wheel values (d_b, rho_s, L, rho_wheel), not A46I8V's; a designation no rule covers is
refused naming it (docs/MODEL.md section 5)."""

import contextlib
import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import FMI_ERROR, LOADS_M10, Log


@contextlib.contextmanager
def initialised(model, name, parameters):
    """An initialised instance with logging on, freed however the test ends (an instance left
    alive would keep calling this test's logger after it is gone)."""
    log = Log()
    slave = model.new(name, log=log, logging_on=True)
    try:
        model.initialise(slave, parameters={"nWheels": 1, **parameters})
        yield slave, log
    finally:
        slave.freeInstance()


def per_wheel_line(log):
    lines = [m for _, _, m in log.records if m.startswith("per-wheel values")]
    assert len(lines) == 1, log.text()
    return lines[0]


def value_of(line, name):
    return float(line.split(f"{name} = ")[1].split(" ")[0])


def outputs_of(model, name, parameters):
    """The outputs after initialisation with `parameters` (no logging), the instance freed."""
    slave = model.new(name)
    try:
        model.initialise(slave, parameters={"nWheels": 1, **parameters})
        return model.get(slave)
    finally:
        slave.freeInstance()


def test_a60k7v_alone_takes_its_own_medium_case_values(model):
    # d_b from the mean measured G_dyn of A60K7V medium (2.17, 3.00 /mm^2) by Eq. 3 with
    # Eq. 4, d_g (1 - G / G_o), d_g = 15.2 / 60 mm, V_g = 0.50; Table 1's rho_s and density;
    # the L of its medium cases (case-values A60K7V-M-10).
    d_g = 15.2e-3 / 60
    g_o = 6 * 0.50 / (math.pi * d_g**2)
    explicit = {"wheel": "A60K7V", "d_b": d_g * (1 - 2.585e6 / g_o), "rho_s": 27e-6, "rho_wheel": 2096.0,
                "L": 0.0017130887479340782}
    alone = outputs_of(model, "a60", {"wheel": "A60K7V"})
    given = outputs_of(model, "a60-given", explicit)
    assert alone["converged"]
    assert alone == given
    a46 = outputs_of(model, "a60-a46", {**explicit, "d_b": 243.5e-6, "rho_s": 29e-6, "rho_wheel": 1854.0})
    assert a46["lc"] != alone["lc"] or a46["Gdyn"] != alone["Gdyn"]


def test_another_designation_builds_by_the_rule_and_a_measured_density_gives_d_b(model):
    with initialised(model, "a80", {"wheel": "A80K7V", "GdynMeasured": 3.1e6}) as (slave, log):
        check_a80k7v(model, slave, log)


def check_a80k7v(model, slave, log):
    line = per_wheel_line(log)
    assert "from GdynMeasured by Eq. 3" in line and "rule of the two paper wheels" in line, line
    d_g = 15.2e-3 / 80
    g_o = 6 * 0.50 / (math.pi * d_g**2)
    assert value_of(line, "d_b") == pytest.approx(d_g * (1 - 3.1e6 / g_o), rel=1e-9)
    out = model.get(slave, ["converged", "lc", "Gdyn"])
    assert out["converged"] and out["lc"] > 0 and math.isfinite(out["Gdyn"])


def test_a_designation_no_rule_covers_is_refused_naming_it(model):
    log = Log()
    slave = model.new("a220", log=log)
    slave.setupExperiment(startTime=0.0)
    model.set(slave, {"nWheels": 1, "wheel": "A220K7V"})
    model.set(slave, LOADS_M10)
    slave.enterInitializationMode()
    try:
        with pytest.raises(FMICallException) as e:
            slave.exitInitializationMode()
        assert e.value.status == FMI_ERROR
        assert "A220K7V" in log.text() and "mesh" in log.text(), log.text()
    finally:
        slave.freeInstance()
