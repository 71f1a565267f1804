"""Stepping the FMU: outputs valid after initialisation, quasi-static steps, Fn = 0, reset,
several instances, and fmpy's simulate_fmu with the two depths of cut as an input table."""

import math
import re
import threading

import numpy as np
from fmpy import simulate_fmu

from conftest import LOADS_M10, LOADS_M20, TEST_PARAMETERS


def test_outputs_are_valid_and_balanced_right_after_initialisation(reference):
    out = reference["M10"]
    assert all(isinstance(v, bool) or math.isfinite(v) for v in out.values())
    assert out["converged"] is True
    assert out["lg"] > 0 and out["lc"] > 0 and out["deltaMax"] > 0
    # Eq. 24 with useMachineStiffness (default true): a_e = a - Fn / k_m, k_m = 2.2 N/(mm um).
    assert math.isclose(out["ae"], LOADS_M10["a"] - LOADS_M10["Fn"] / 2.2e9, rel_tol=1e-12)
    assert out["Nc"] == round(out["NcMean"])


def test_step_outputs_depend_only_on_the_loads_not_on_the_step_size_or_history(model, reference):
    slave = model.new("quasi-static")
    model.initialise(slave)
    assert model.get(slave) == reference["M10"]
    t = 0.0
    for h, loads, case in [(0.5, LOADS_M20, "M20"), (1e-3, LOADS_M10, "M10"), (7.0, LOADS_M20, "M20"),
                           (0.25, LOADS_M20, "M20")]:
        model.set(slave, loads)
        slave.doStep(t, h)
        t += h
        assert model.get(slave) == reference[case], f"step of {h} s to {case}"
    assert slave.getRealStatus(2) == t  # fmi2LastSuccessfulTime
    slave.terminate()
    slave.freeInstance()


def test_zero_normal_force_is_legal_and_means_no_contact(model):
    slave = model.new("no-contact")
    model.initialise(slave, loads={"Fn": 0.0, "Ft": 0.0, "a": 10e-6})
    out = model.get(slave)
    assert out["lc"] == 0 and out["Nc"] == 0 and out["NcMean"] == 0
    assert out["deltaMax"] == 0 and out["fGritMax"] == 0 and out["pApparent"] == 0
    pressures = [n for n in model.variables if re.fullmatch(r"pressure\[\d+\]", n)]
    assert pressures, "the model description declares no pressure[i] output"
    assert all(out[n] == 0 for n in pressures)
    slave.freeInstance()


def test_reset_returns_to_the_library_defaults_and_reproduces_the_first_run(model, reference):
    slave = model.new("reset")
    model.initialise(slave)
    model.set(slave, LOADS_M20)
    slave.doStep(0.0, 1.0)
    slave.reset()
    slave.enterInitializationMode()
    # Values can be read again in initialisation mode: the parameters are the defaults.
    starts = {n: model.variables[n].start for n in ["nWheels", "wheel"]}
    assert {n: str(v) for n, v in model.get(slave, starts).items()} == {n: str(v) for n, v in starts.items()}
    model.set(slave, TEST_PARAMETERS)
    slave.exitInitializationMode()
    # The inputs are back at their start values (case M-10), so are the outputs.
    assert model.get(slave, ["Fn", "Ft", "a"]) == LOADS_M10
    assert model.get(slave) == reference["M10"]
    slave.freeInstance()


def run_case(model, name, results, parameters=TEST_PARAMETERS):
    slave = model.new(name)
    model.initialise(slave, parameters)
    first = model.get(slave)
    model.set(slave, LOADS_M20)
    slave.doStep(0.0, 1.0)
    results[name] = {"M10": first, "M20": model.get(slave)}
    slave.terminate()
    slave.freeInstance()


def test_two_instances_in_one_process_give_the_results_of_one(model, reference):
    a, b = model.new("a"), model.new("b")
    model.initialise(a)
    model.initialise(b)
    assert model.get(a) == reference["M10"] and model.get(b) == reference["M10"]
    model.set(a, LOADS_M20)
    model.set(b, {"Fn": 0.0})  # b's loads must not leak into a
    a.doStep(0.0, 1.0)
    b.doStep(0.0, 1.0)
    assert model.get(a) == reference["M20"]
    assert model.get(b)["lc"] == 0
    a.freeInstance()
    b.freeInstance()


def test_two_instances_in_two_threads_give_the_results_of_one(model, reference, tmp_path):
    results = {}
    # Each its own, empty cache, so that both build their wheel at the same time.
    threads = [threading.Thread(target=run_case, args=(
        model, f"thread{i}", results, dict(TEST_PARAMETERS, packingCache=str(tmp_path / f"cache{i}"))))
        for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == {"thread0": reference, "thread1": reference}


def test_simulate_fmu_steps_the_two_depths_of_cut_of_an_input_table(model, reference):
    signals = np.array(
        [(0.0, LOADS_M10["Fn"], LOADS_M10["Ft"], LOADS_M10["a"]),
         (1.0, LOADS_M20["Fn"], LOADS_M20["Ft"], LOADS_M20["a"])],
        dtype=[("time", np.float64), ("Fn", np.float64), ("Ft", np.float64), ("a", np.float64)],
    )
    names = ["lc", "lg", "ae", "deltaMax", "Nc", "Gdyn", "converged"]
    result = simulate_fmu(str(model.path), start_time=0.0, stop_time=2.0, output_interval=1.0,
                          input=signals, start_values=dict(TEST_PARAMETERS), output=names)
    assert list(result["time"]) == [0.0, 1.0, 2.0]
    # Row 0: after initialisation with the loads of t = 0; row 1: the step [0, 1] with those
    # loads; row 2: the step [1, 2] with the loads of t = 1.
    for row, case in [(0, "M10"), (1, "M10"), (2, "M20")]:
        for n in names:
            assert result[n][row] == reference[case][n], f"{n} at row {row}"
