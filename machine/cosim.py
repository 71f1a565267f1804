"""The coupled system of an OSP system structure file, checked and run by two masters.

- `read_structure` reads OspSystemStructure.xml (the connections, the initial values, the
  step size); `check_structure` holds it against the FMUs' modelDescription.xml and refuses
  a connection of mismatched units or types, a wrong direction, an unknown variable, or an
  input left unset (neither connected nor given an InitialValue: it would run silently at
  its start value, e.g. GrindingContact's loads of case M-10);
- `run_libcosim` runs the file with libcosim (libcosimpy);
- `run_fmpy` runs the same file with an fmpy master loop (FMU2Slave) that steps like
  libcosim's fixed-step algorithm: every simulator steps from the same inputs, then every
  connection carries the new outputs to the inputs (a Jacobi scheme);
- both return a `Series`: the time and every recorded variable, after every step.
"""

import csv
import dataclasses
import pathlib
import xml.etree.ElementTree as ET

import numpy as np

from grinding_contact.driver import Log, Model

OSP = "{http://opensimulationplatform.com/MSMI/OSPSystemStructure}"
TYPES = ("Real", "Integer", "Boolean", "String")


class StructureError(ValueError):
    """A system structure that cannot run as written; the message names every problem."""


@dataclasses.dataclass
class Simulator:
    name: str
    source: pathlib.Path
    # variable name -> (FMI type, value)
    initial_values: dict


@dataclasses.dataclass
class Connection:
    """An output (`source`) feeding an input (`target`), each (simulator, variable)."""

    source: tuple
    target: tuple


@dataclasses.dataclass
class Structure:
    path: pathlib.Path
    start_time: float
    step_size: float
    simulators: dict
    connections: list


@dataclasses.dataclass
class Variable:
    name: str
    value_reference: int
    type: str
    causality: str
    unit: str  # "" when the variable declares none


def _parse_value(kind, text):
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        if text not in ("true", "false", "1", "0"):
            raise StructureError(f"Boolean value '{text}': must be true or false")
        return text in ("true", "1")
    return text


def read_structure(path):
    """The structure of an OspSystemStructure.xml (FMU sources relative to its folder)."""
    path = pathlib.Path(path)
    root = ET.parse(path).getroot()

    def text(tag, default=None):
        node = root.find(OSP + tag)
        if node is None:
            if default is None:
                raise StructureError(f"{path}: no <{tag}>")
            return default
        return node.text.strip()

    step_size = float(text("BaseStepSize"))
    if not step_size > 0:
        raise StructureError(f"{path}: BaseStepSize = {step_size}: must be > 0")
    algorithm = text("Algorithm", "fixedStep")
    if algorithm != "fixedStep":
        raise StructureError(f"{path}: Algorithm = {algorithm}: the fmpy master steps as 'fixedStep' only")
    simulators = {}
    for node in root.iter(OSP + "Simulator"):
        if node.get("stepSize") is not None and float(node.get("stepSize")) != step_size:
            raise StructureError(
                f"{path}: simulator {node.get('name')}: stepSize = {node.get('stepSize')}: "
                f"the fmpy master steps every simulator with BaseStepSize = {step_size}")
        values = {}
        for value in node.iter(OSP + "InitialValue"):
            typed = [child for child in value if child.tag[len(OSP):] in TYPES]
            if len(typed) != 1:
                raise StructureError(f"{path}: InitialValue of {node.get('name')}.{value.get('variable')}: needs one of {TYPES}")
            kind = typed[0].tag[len(OSP):]
            values[value.get("variable")] = (kind, _parse_value(kind, typed[0].get("value")))
        simulators[node.get("name")] = Simulator(node.get("name"), path.parent / node.get("source"), values)
    connections = []
    for node in root.iter(OSP + "VariableConnection"):
        ends = [(v.get("simulator"), v.get("name")) for v in node.iter(OSP + "Variable")]
        if len(ends) != 2:
            raise StructureError(f"{path}: a VariableConnection needs two Variables, has {ends}")
        connections.append(Connection(ends[0], ends[1]))
    return Structure(path, float(text("StartTime", "0")), step_size, simulators, connections)


def model_variables(fmu):
    """name -> Variable of an FMU's modelDescription.xml (an Enumeration connects as an
    Integer)."""
    model = Model(fmu)
    return {name: Variable(name, v.valueReference, v.type if v.type in TYPES else "Integer", v.causality,
                           model.unit(name))
            for name, v in model.variables.items()}


def check_structure(structure):
    """The variables of every simulator (name -> name -> Variable), once the structure has
    passed every check; otherwise a StructureError that lists each problem."""
    problems = []
    variables = {}
    for sim in structure.simulators.values():
        if not sim.source.is_file():
            problems.append(f"simulator '{sim.name}': FMU {sim.source} not found")
            continue
        variables[sim.name] = model_variables(sim.source)

    def lookup(end, what):
        sim, name = end
        if sim not in structure.simulators:
            problems.append(f"{what} {sim}.{name}: no simulator '{sim}' (there are {sorted(structure.simulators)})")
            return None
        if sim not in variables:
            return None
        if name not in variables[sim]:
            problems.append(f"{what} {sim}.{name}: '{sim}' has no variable '{name}'")
            return None
        return variables[sim][name]

    set_inputs = {}
    for c in structure.connections:
        label = f"connection {c.source[0]}.{c.source[1]} -> {c.target[0]}.{c.target[1]}"
        source, target = lookup(c.source, "source of"), lookup(c.target, "target of")
        if source is None or target is None:
            continue
        if source.causality != "output":
            problems.append(f"{label}: the source has causality '{source.causality}', must be 'output'")
        if target.causality != "input":
            problems.append(f"{label}: the target has causality '{target.causality}', must be 'input'")
        if source.type != target.type:
            problems.append(f"{label}: type {source.type} feeds type {target.type}; they must be the same")
        elif source.unit != target.unit:
            problems.append(
                f"{label}: unit '{source.unit or '(none)'}' feeds unit '{target.unit or '(none)'}'; "
                f"they must be the same (convert in the source FMU, or connect another output)"
            )
        if c.target in set_inputs:
            problems.append(f"{label}: {c.target[0]}.{c.target[1]} is already fed by {set_inputs[c.target]}")
        set_inputs[c.target] = f"{c.source[0]}.{c.source[1]}"
    for sim in structure.simulators.values():
        if sim.name not in variables:
            continue
        for name, (kind, value) in sim.initial_values.items():
            v = lookup((sim.name, name), "InitialValue of")
            if v is None:
                continue
            # FMI 2.0 sets an Enumeration through fmi2SetInteger: an Integer value sets it.
            if v.type != kind and not (v.type == "Enumeration" and kind == "Integer"):
                problems.append(f"InitialValue of {sim.name}.{name}: given as {kind} = {value}, the variable is {v.type}")
            if v.causality not in ("parameter", "input"):
                problems.append(f"InitialValue of {sim.name}.{name}: causality '{v.causality}' cannot be set")
            if (sim.name, name) in set_inputs:
                problems.append(f"InitialValue of {sim.name}.{name}: the input is also fed by {set_inputs[(sim.name, name)]}")
        for v in variables[sim.name].values():
            if v.causality == "input" and (sim.name, v.name) not in set_inputs and v.name not in sim.initial_values:
                problems.append(
                    f"input {sim.name}.{v.name} ({v.type}, unit '{v.unit or '(none)'}') is unset: "
                    f"connect an output to it or give it an InitialValue"
                )
    if problems:
        raise StructureError(f"{structure.path}: refused:\n  " + "\n  ".join(problems))
    return variables


@dataclasses.dataclass
class Series:
    """Recorded values after every communication step: `time` and `values["sim.var"]`."""

    time: np.ndarray
    values: dict
    units: dict
    log: list = dataclasses.field(default_factory=list)  # (simulator, status, message) from the FMUs

    def __getitem__(self, key):
        return self.values[key]

    def write_csv(self, path):
        """Time and every recorded variable, SI, the unit in each column's header."""
        names = list(self.values)
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["time [s]"] + [f"{n} [{self.units[n]}]" if self.units[n] else n for n in names])
            columns = [self.values[n] for n in names]
            for k, t in enumerate(self.time):
                writer.writerow([repr(float(t))] + [repr(float(c[k])) for c in columns])


def recorded(structure, variables, extra=()):
    """What to record: the source (output) of every connection, which is also what its
    input holds after the step, then `extra` ("sim.var")."""
    names = []
    for c in structure.connections:
        names.append(f"{c.source[0]}.{c.source[1]}")
    for name in extra:
        if name not in names:
            names.append(name)
    for name in names:
        sim, var = name.split(".", 1)
        if sim not in variables or var not in variables[sim]:
            raise StructureError(f"recorded variable {name}: no such simulator variable")
    return names


def _steps(structure, stop_time):
    n = round((stop_time - structure.start_time) / structure.step_size)
    if n < 1:
        raise StructureError(f"stop time {stop_time} s: must be at least one step ({structure.step_size} s) after the start")
    return n


def run_libcosim(structure, stop_time, extra=(), log_level="error"):
    """Run the structure file with libcosim's fixed-step algorithm until `stop_time`."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    variables = check_structure(structure)
    names = recorded(structure, variables, extra)
    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    execution = CosimExecution.from_osp_config_file(str(structure.path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    index = {sim: execution.slave_index_from_instance_name(sim) for sim in structure.simulators}
    readers = {"Real": observer.last_real_values, "Integer": observer.last_integer_values,
               "Boolean": observer.last_boolean_values}
    n = _steps(structure, stop_time)
    time = np.empty(n)
    values = {name: np.empty(n) for name in names}
    for k in range(n):
        if not execution.step():
            raise RuntimeError(f"libcosim: step {k} (t = {structure.start_time + k * structure.step_size} s) failed")
        time[k] = execution.status().current_time * 1e-9
        for name in names:
            sim, var = name.split(".", 1)
            v = variables[sim][var]
            values[name][k] = readers[v.type](slave_index=index[sim], variable_references=[v.value_reference])[0]
    units = {name: variables[name.split('.', 1)[0]][name.split('.', 1)[1]].unit for name in names}
    return Series(time, values, units)


def run_fmpy(structure, stop_time, extra=()):
    """Run the same structure with an fmpy master loop of FMU2Slave instances, stepping as
    libcosim's fixed-step algorithm does."""
    variables = check_structure(structure)
    names = recorded(structure, variables, extra)
    log = []
    host_log = Log(lambda instance, status, category, message: log.append((instance, status, message)))
    models, slaves = {}, {}
    for sim in structure.simulators.values():
        models[sim.name] = Model(sim.source)
        slaves[sim.name] = models[sim.name].new(sim.name, log=host_log)

    def get(sim, var):
        return models[sim].get(slaves[sim], [var])[var]

    def put(sim, var, value):
        models[sim].set(slaves[sim], {var: value})

    def transfer():
        outputs = [(c, get(*c.source)) for c in structure.connections]
        for c, value in outputs:
            put(*c.target, value)

    try:
        for sim in structure.simulators.values():
            slaves[sim.name].setupExperiment(startTime=structure.start_time)
            for var, (kind, value) in sim.initial_values.items():
                put(sim.name, var, value)
        for slave in slaves.values():
            slave.enterInitializationMode()
        transfer()
        for slave in slaves.values():
            slave.exitInitializationMode()
        transfer()
        n = _steps(structure, stop_time)
        time = np.empty(n)
        values = {name: np.empty(n) for name in names}
        for k in range(n):
            t = structure.start_time + k * structure.step_size
            for sim, slave in slaves.items():
                status = slave.doStep(currentCommunicationPoint=t, communicationStepSize=structure.step_size)
                if status not in (None, 0):
                    raise RuntimeError(f"fmpy: {sim}.doStep at t = {t} s returned status {status}")
            transfer()
            time[k] = structure.start_time + (k + 1) * structure.step_size
            for name in names:
                values[name][k] = get(*name.split(".", 1))
    finally:
        for slave in slaves.values():
            try:
                slave.terminate()
            finally:
                slave.freeInstance()
    units = {name: variables[name.split('.', 1)[0]][name.split('.', 1)[1]].unit for name in names}
    return Series(time, values, units, log)


MACHINE_DIR = pathlib.Path(__file__).resolve().parent


def lay_out(run_dir, grinding_contact_fmu, structure=MACHINE_DIR / "OspSystemStructure.xml"):
    """A folder that runs as is: the structure file, SurfaceGrinder.fmu built by pythonfmu
    from machine/SurfaceGrinder.py, and a copy of GrindingContact.fmu. Returns the
    structure file's path there."""
    import shutil
    import subprocess
    import sys

    run_dir = pathlib.Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    grinding_contact_fmu = pathlib.Path(grinding_contact_fmu)
    if not grinding_contact_fmu.is_file():
        raise FileNotFoundError(f"GrindingContact FMU {grinding_contact_fmu} not found (scripts/test-fmu packs it)")
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(MACHINE_DIR / "SurfaceGrinder.py"),
                    "-d", str(run_dir)], check=True, stdout=subprocess.DEVNULL)
    shutil.copyfile(grinding_contact_fmu, run_dir / "GrindingContact.fmu")
    shutil.copyfile(structure, run_dir / "OspSystemStructure.xml")
    return run_dir / "OspSystemStructure.xml"


def parameter(structure, variables, simulator, name):
    """A parameter's value in the structure: its InitialValue there, else its start value."""
    sim = structure.simulators[simulator]
    if name in sim.initial_values:
        return sim.initial_values[name][1]
    v = Model(sim.source).variables.get(name)
    if v is None:
        raise StructureError(f"{simulator}.{name}: no such variable")
    return float(v.start) if v.type == "Real" else int(v.start)


def program_duration(structure, variables):
    """The machine's whole infeed program: (infeed + spark-out passes) x one pass's time."""
    value = lambda name: parameter(structure, variables, "machine", name)
    passes = value("infeedPasses") + value("sparkOutPasses")
    return passes * (value("workpieceLength") + 2 * value("overrun")) / value("workSpeed")
