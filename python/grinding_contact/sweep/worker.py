"""On a Dask worker: one group of points, one FMU instance.

This module and the driver are shipped to the workers by value (cluster.run_study registers
them with cloudpickle), so that a worker needs the pinned packages (fmpy, dask, distributed),
not this repository: they import nothing else of the package.
"""

import os
import shutil
import tempfile
import time
import zipfile

from grinding_contact.driver import FMI_DISCARD, FMI_PENDING, FMI_WARNING, Log, Model, free


def _local_fmu(fmu):
    """The path of the FMU on this worker: `fmu` when it is an absolute path to a file here
    (run_group called directly), else the upload of that name in the worker's directory."""
    if os.path.isabs(fmu) and os.path.isfile(fmu):
        return fmu
    from distributed import get_worker

    path = os.path.join(get_worker().local_directory, os.path.basename(fmu))
    if not os.path.isfile(path):
        raise RuntimeError(f"{fmu}: not uploaded to this worker ({path} missing)")
    return path


def _extracted(path):
    """The FMU extracted once beside it (the name carries its content hash): a rename makes
    concurrent extractions safe."""
    target = path + ".d"
    if not os.path.isdir(target):
        tmp = tempfile.mkdtemp(prefix=os.path.basename(target) + ".", dir=os.path.dirname(path))
        with zipfile.ZipFile(path) as z:
            z.extractall(tmp)
        try:
            os.rename(tmp, target)
        except OSError:  # another task of this worker got there first
            shutil.rmtree(tmp, ignore_errors=True)
    return target


def run_group(fmu, parameters, points):
    """Runs one group on this process: instantiates the FMU, sets `parameters` and the loads of
    the first point, initialises (builds the wheels), then per point sets its inputs and does
    one fmi2DoStep(t = k, h = 1 s). Returns one row per point: {"key", "values" (every
    parameter and input as the instance holds them), "outputs", "initTime", "initCpuTime" (the
    CPU time of this process during the initialisation: below initTime when the cores are
    shared), "stepTime", "worker", "warning" (the FMU's warnings at the point's step, e.g. an
    unconverged equilibrium), "error"}. A failed initialisation fails every point of the group; a failed step
    fails its point and the next point gets a new instance. Never raises for a model error."""
    try:
        from distributed import get_worker

        worker = get_worker().address
    except (ImportError, ValueError):
        worker = f"pid {os.getpid()}"
    path = _local_fmu(fmu)
    model = Model(path, unzipdir=_extracted(path))
    messages = []  # (status, text) of the FMU's log since the point's step began

    def record(instance, status, category, message):
        if status >= FMI_WARNING:  # warning and worse: what a row should say
            messages.append((status, message))

    log = Log(record)

    def said(least, most):
        return "; ".join(dict.fromkeys(text for status, text in messages if least <= status <= most))

    def failure(e):
        return said(FMI_DISCARD, FMI_PENDING)[-2000:] or f"{type(e).__name__}: {e}"

    rows, slave, init_time, init_cpu, k = [], None, 0.0, 0.0, 0
    for index, point in enumerate(points):
        loads = {n: v for n, v in point["values"].items() if n in model.inputs}
        row = {"key": point["key"], "values": {}, "outputs": {}, "initTime": None, "initCpuTime": None,
               "stepTime": None, "worker": worker, "warning": "", "error": ""}
        try:
            if slave is None:
                t0, cpu0 = time.perf_counter(), time.process_time()
                slave = model.new(f"sweep-{point['key']}", log=log, logging_on=False)
                slave.setupExperiment(startTime=0.0)
                model.set(slave, parameters)
                model.set(slave, loads)
                try:
                    slave.enterInitializationMode()
                    slave.exitInitializationMode()
                except Exception as e:
                    text = failure(e)
                    for p in points[index:]:
                        rows.append({**row, "key": p["key"], "error": f"initialisation failed: {text}"})
                    free(slave)
                    return rows
                init_time, init_cpu, k = time.perf_counter() - t0, time.process_time() - cpu0, 0
            # The step repeats any warning of the initialisation at the same loads.
            messages.clear()
            model.set(slave, loads)
            t0 = time.perf_counter()
            slave.doStep(currentCommunicationPoint=float(k), communicationStepSize=1.0)
            row["stepTime"] = time.perf_counter() - t0
            k += 1
            row["initTime"], row["initCpuTime"] = init_time, init_cpu
            row["values"] = model.get(slave, model.settable)
            row["outputs"] = model.get(slave, model.outputs)
            row["warning"] = said(FMI_WARNING, FMI_WARNING)
        except Exception as e:
            row["error"] = failure(e)
            if slave is not None:
                free(slave)
            slave = None
        rows.append(row)
        messages.clear()
    if slave is not None:
        free(slave)
    del log  # the FMU may log until freeInstance: the callbacks live until here
    return rows
