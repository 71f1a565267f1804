"""One FMU driver over fmpy: an FMU's model description, its instances, values set and read by
variable name, and the host's logger.

Nothing here knows GrindingContact's variables: every name, type, value reference and
enumeration item comes from the FMU's own modelDescription.xml, so a variable added to the FMU
(a parameter, an enumeration) is set and read without a change here. The sweep, the machine
coupling (machine/cosim.py), the validation run and the fmpy tests drive their instances
through it; it works for any FMI 2.0 Co-Simulation FMU (the machine coupling drives a
pythonfmu FMU with it too).
"""

import ctypes
import difflib
import pathlib

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage

FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR, FMI_FATAL, FMI_PENDING = range(6)
STATUS_NAMES = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")


def _text(value):
    """A C string from the FMU as str ("" for a null pointer: pythonfmu logs no category)."""
    if value is None:
        return ""
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)


class Log:
    """Host logger callbacks for FMU instances. Each message goes to
    `record(instance, status, category, message)` (all decoded); by default it is appended
    to `records` as (status, category, message). The callbacks live as long as this object:
    keep it until the instances that log to it are freed."""

    def __init__(self, record=None):
        # Not the module's names: the sweep ships this class to its workers by value, and a
        # ctypes function type does not pickle; imported on the worker, it needs not.
        from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        self.records = []
        self._record = record or (lambda instance, status, category, message:
                                  self.records.append((status, category, message)))
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.logger = self._logger

    def _log(self, environment, instance_name, status, category, message):
        self._record(_text(instance_name), status, _text(category), _text(message))

    def categories(self):
        return {c for _, c, _ in self.records}

    def text(self):
        return "\n".join(m for _, _, m in self.records)

    def clear(self):
        self.records.clear()


class AbandonedInstance(RuntimeError):
    """An FMI call not made: an instance of the FMU returned fmi2Fatal before it (`fatal`, the
    FMICallException of that call)."""

    def __init__(self, call, fatal):
        super().__init__(f"{call} not called: {fatal.function} of instance {fatal.instance!r} returned fmi2Fatal, "
                         "after which FMI 2.0 allows no call to any instance of the FMU")
        self.fatal = fatal


class FMU2Instance(FMU2Slave):
    """fmpy's FMU2Slave keeping FMI 2.0's rule for fmi2Fatal ("the model computations are
    irreparably corrupted for all FMU instances [...] It is not possible to call any other
    function for any of the FMU instances"): once a call of an instance of `model` returned
    fmi2Fatal, terminate() and freeInstance() of each of its instances do nothing (the
    instance and the library stay in memory) and every other FMI call raises
    AbandonedInstance instead of reaching the FMU.

    The pythonfmu 0.7.0 machine FMU is why: it answers any Python exception with fmi2Fatal
    after releasing its Python objects (handle_py_exception's cleanPyObject), and releases them
    again in fmi2FreeInstance (~PySlaveInstance), so a host that frees the instance after the
    fatal status drops references it no longer holds (the slave object's, its log queue's and
    the slave class's): the log queue is freed while the slave still refers to it, and the
    garbage collector later crashes on it (the heap damage of docs/ROBUSTNESS.md). GrindingContact never returns fmi2Fatal. (The name starts with FMU2:
    fmpy picks the prefix of the functions it loads from the class's name.)"""

    def __init__(self, model, **kwargs):
        self._fatal_model = model
        super().__init__(**kwargs)

    def _call(self, fname, *args):
        fatal = self._fatal_model.fatal
        if fatal is not None:
            raise AbandonedInstance(fname, fatal)
        try:
            return super()._call(fname, *args)
        except FMICallException as e:
            if e.status == FMI_FATAL:
                e.instance = self.instanceName
                self._fatal_model.fatal = e
            raise

    def terminate(self):
        if self._fatal_model.fatal is None:
            return super().terminate()

    def freeInstance(self):
        if self._fatal_model.fatal is None:
            super().freeInstance()


class Model:
    """An FMU: its model description, its variables by name and the extracted copy its
    instances load the library from. `fatal`: the FMICallException of the first call of one
    of its instances that returned fmi2Fatal, if any (then its instances are abandoned: FMU2Instance)."""

    def __init__(self, path, unzipdir=None):
        """`unzipdir`: an extracted copy to load the library from (default: `path` extracted
        on the first instance)."""
        self.path = pathlib.Path(path)
        self.description = read_model_description(str(path))
        self._unzipdir = unzipdir
        self.variables = {v.name: v for v in self.description.modelVariables}
        by = lambda *causalities: [n for n, v in self.variables.items() if v.causality in causalities]
        self.parameters = by("parameter")
        self.inputs = by("input")
        self.outputs = by("output")
        self.settable = by("parameter", "input")
        self.fatal = None

    @property
    def unzipdir(self):
        if self._unzipdir is None:
            self._unzipdir = extract(str(self.path))
        return self._unzipdir

    def variable(self, name):
        """The model variable `name`, or KeyError naming the closest names."""
        v = self.variables.get(name)
        if v is None:
            close = difflib.get_close_matches(name, list(self.variables), n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise KeyError(f"{self.path.name} has no variable {name!r}{hint}")
        return v

    def vr(self, name):
        return self.variable(name).valueReference

    def unit(self, name):
        """The variable's unit, its own or its declared type's; "" when it has none."""
        v = self.variable(name)
        return v.unit or (v.declaredType.unit if v.declaredType else None) or ""

    def enumeration_items(self, name):
        """{item name: value} of an Enumeration variable."""
        return {item.name: int(item.value) for item in self.variable(name).declaredType.items}

    def new(self, name="instance", log=None, logging_on=False):
        """A new instance (fmi2Instantiate), logging to `log` (a Log; default fmpy's printer): a
        FMU2Instance, abandoned rather than freed after an fmi2Fatal."""
        if self.fatal is not None:
            raise AbandonedInstance(f"fmi2Instantiate of {name!r}", self.fatal)
        slave = FMU2Instance(
            self,
            guid=self.description.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate(callbacks=log.callbacks if log else None, loggingOn=logging_on)
        return slave

    def fmi_value(self, name, value):
        """`value` as the FMI type of `name` takes it: float (Real), int (Integer; Enumeration,
        which also takes an item's name), bool (Boolean, also "true"/"false") or str."""
        v = self.variable(name)
        if v.type == "Real":
            return float(value)
        if v.type == "Integer":
            return int(value)
        if v.type == "Enumeration":
            if isinstance(value, str) and not value.strip().lstrip("-").isdigit():
                items = self.enumeration_items(name)
                if value.strip() not in items:
                    raise ValueError(f"{name} = {value!r}: allowed one of {', '.join(items)}")
                return items[value.strip()]
            return int(value)
        if v.type == "Boolean":
            if isinstance(value, str):
                return value.strip().lower() in ("true", "1")
            return bool(value)
        return str(value)

    def set(self, slave, values):
        """Sets {name: value} on `slave`, one fmi2Set call per variable, in the given order."""
        for name, value in values.items():
            v = self.variable(name)
            vr, x = [v.valueReference], self.fmi_value(name, value)
            if v.type == "Real":
                slave.setReal(vr, [x])
            elif v.type in ("Integer", "Enumeration"):
                slave.setInteger(vr, [x])
            elif v.type == "Boolean":
                slave.setBoolean(vr, [x])
            else:
                slave.setString(vr, [x])

    def get(self, slave, names=None):
        """{name: value} of `names` (default: every output) as `slave` holds them: float, int
        (Integer, Enumeration), bool or str."""
        out = {}
        for name in self.outputs if names is None else names:
            v = self.variable(name)
            vr = [v.valueReference]
            if v.type == "Real":
                out[name] = slave.getReal(vr)[0]
            elif v.type in ("Integer", "Enumeration"):
                out[name] = slave.getInteger(vr)[0]
            elif v.type == "Boolean":
                out[name] = bool(slave.getBoolean(vr)[0])
            else:
                out[name] = _text(slave.getString(vr)[0])
        return out

    def initialise(self, slave, *values, start_time=0.0):
        """fmi2SetupExperiment, each {name: value} of `values` set in turn, then the
        initialisation mode entered and left."""
        slave.setupExperiment(startTime=start_time)
        for v in values:
            self.set(slave, v)
        slave.enterInitializationMode()
        slave.exitInitializationMode()


def free(slave):
    """fmi2Terminate and fmi2FreeInstance, whatever state the instance is in (an error of
    either is not the caller's to handle: the instance is gone either way; after an fmi2Fatal
    neither is called, FMU2Instance)."""
    for call in (slave.terminate, slave.freeInstance):
        try:
            call()
        except Exception:
            pass


# fmpy's native logging proxy (fmpy/logging: addLoggerProxy, logMessage) keeps one
# process-wide pointer, s_logger, to the logger of the last simulate_fmu(logger=...) call, and
# that logger's ctypes callback is freed when the call returns. Every FMU instance of the
# process that logs through fmpy's default callbacks afterwards (FMU2Slave.instantiate() without
# callbacks) calls freed memory: the segfault in fmi2ExitInitializationMode of docs/ROBUSTNESS.md.
# simulate_logged points the proxy back at a callback of fmpy's own printLogMessage that lives
# as long as the process.
_PROXY_LOGGER = fmi2CallbackLoggerTYPE(printLogMessage)
_PROXY_CALLBACKS = fmi2CallbackFunctions()


def restore_fmpy_logger_proxy():
    """Points fmpy's process-wide logging proxy at a logger that outlives every simulation."""
    from fmpy.logging import addLoggerProxy

    # addLoggerProxy takes the struct's logger as its target and writes the proxy in its place
    # (and does nothing when it finds the proxy there): the live callback goes in each time.
    _PROXY_CALLBACKS.logger = _PROXY_LOGGER
    addLoggerProxy(ctypes.byref(_PROXY_CALLBACKS))


def simulate_logged(fmu, logger, **arguments):
    """fmpy's simulate_fmu with `logger`, leaving fmpy's logging proxy on a live logger."""
    try:
        return simulate_fmu(str(fmu), logger=logger, **arguments)
    finally:
        restore_fmpy_logger_proxy()
