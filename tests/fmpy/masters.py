#!/usr/bin/env python3
"""Steps GrindingContact.fmu in a real co-simulation master, as a user of that master would,
and writes every output as JSON to OUT.json: {"M10": {...}, "M20": {...}}.

    masters.py libcosim|ecos FMU SETUP.json OUT.json

SETUP.json holds "parameters" and "loads_start", "loads_step" (name -> value; the types come
from the FMU's own model description). The run: the parameters and the start loads before
initialisation, the outputs after the first step (the start loads: the outputs of
initialisation kept), then the step loads and one more step of 1 s. JSON floats are written
with repr, which reads back to the same double: the caller compares to the last digit.

Run by tests/fmpy/test_fmu_masters.py in a child process each, so that the masters' own
native libraries (libcosim with its FMI Library and Boost, Ecos with TBB) and their log
output stay out of the test process.
"""

import json
import sys

from fmpy import read_model_description


def run_libcosim(fmu, variables, setup):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    # Warnings and worse (libcosim logs to stdout): the caller checks which ones.
    log_output_level(CosimLogLevel.WARNING)
    # libcosim counts time in nanoseconds.
    execution = CosimExecution.from_step_size(step_size=1_000_000_000)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu), instance_name="contact"))
    known = {v.name.decode(): v for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=override)

    initial = {"Real": execution.real_initial_value, "Integer": execution.integer_initial_value,
               "Boolean": execution.boolean_initial_value, "String": execution.string_initial_value}
    for name, value in {**setup["parameters"], **setup["loads_start"]}.items():
        if name not in known:
            raise SystemExit(f"masters.py: libcosim does not list the variable {name}")
        if not initial[variables[name].type](index, known[name].reference, value):
            raise SystemExit(f"masters.py: libcosim refused the initial value {name} = {value!r}")

    def outputs():
        out = {}
        read = {"Real": observer.last_real_values, "Integer": observer.last_integer_values,
                "Boolean": observer.last_boolean_values}
        for name, v in variables.items():
            if v.causality == "output":
                value = read[v.type](index, [known[name].reference])[0]
                out[name] = bool(value) if v.type == "Boolean" else value
        return out

    if not execution.step(1):
        raise SystemExit(f"masters.py: libcosim's first step failed: {execution.status()}")
    first = outputs()
    names = list(setup["loads_step"])
    if not override.slave_real_values(index, [known[n].reference for n in names],
                                      [float(setup["loads_step"][n]) for n in names]):
        raise SystemExit("masters.py: libcosim refused the step loads")
    if not execution.step(1):
        raise SystemExit(f"masters.py: libcosim's second step failed: {execution.status()}")
    return {"M10": first, "M20": outputs()}


def run_ecos(fmu, variables, setup):
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
    from ecospy.EcosParameterSet import EcosParameterSet

    # Ecos logs what the FMU reports (fmi2Error and fmi2Warning among it) at its debug level
    # only, and goes on after an fmi2Error: the caller checks the log.
    EcosLib.set_log_level("debug")
    structure = EcosSimulationStructure()
    structure.add_model("contact", str(fmu))
    parameters = EcosParameterSet()
    add = {"Real": parameters.add_real, "Integer": parameters.add_int, "Boolean": parameters.add_bool,
           "String": parameters.add_string}
    for name, value in {**setup["parameters"], **setup["loads_start"]}.items():
        add[variables[name].type](f"contact::{name}", value)
    structure.add_parameter_set("case", parameters)
    simulation = EcosSimulation(structure=structure, step_size=1.0)
    if not simulation.init(parameter_set="case"):
        raise SystemExit(f"masters.py: Ecos could not initialise: {EcosLib.get_last_error()}")

    def outputs():
        out = {}
        get = {"Real": simulation.get_real, "Integer": simulation.get_integer, "Boolean": simulation.get_bool}
        for name, v in variables.items():
            if v.causality == "output":
                value = get[v.type](f"contact::{name}")
                out[name] = bool(value) if v.type == "Boolean" else value
        return out

    simulation.step(1)
    first = outputs()
    for name, value in setup["loads_step"].items():
        simulation.set_real(f"contact::{name}", float(value))
    simulation.step(1)
    if simulation.get_time() != 2.0:
        raise SystemExit(f"masters.py: Ecos stands at t = {simulation.get_time()} s after two steps of 1 s")
    result = {"M10": first, "M20": outputs()}
    simulation.terminate()
    simulation.free()
    return result


def main():
    if len(sys.argv) != 5 or sys.argv[1] not in ("libcosim", "ecos"):
        raise SystemExit("usage: masters.py libcosim|ecos FMU SETUP.json OUT.json")
    master, fmu, setup_path, out_path = sys.argv[1:]
    with open(setup_path) as f:
        setup = json.load(f)
    variables = {v.name: v for v in read_model_description(fmu).modelVariables}
    unknown = [n for part in ("parameters", "loads_start", "loads_step") for n in setup[part] if n not in variables]
    if unknown:
        raise SystemExit(f"masters.py: no such variables in {fmu}: {unknown}")
    run = run_libcosim if master == "libcosim" else run_ecos
    result = run(fmu, variables, setup)
    # Written at the end only: a master that fails leaves no file.
    with open(out_path, "w") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
