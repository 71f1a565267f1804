"""A user's long study in one process: the FMU loaded anew from a fresh folder again and again.

    python long_process.py FMU LOADS

fmpy's simulate_fmu extracts the FMU into a new folder at every call, so every call is a new
dlopen of a new copy of the library. This does the same by hand with fmpy: a first load and
free (the level the rest must return to), then LOADS fresh copies, each extracted into its own
folder, instantiated, initialised with the default ensemble (from the cache the first load
filled) and stepped twice; the instance of the previous copy stays alive across that load and
is freed after it (fmi2Terminate, fmi2FreeInstance, fmpy's freeLibrary), and its folder
removed. After every free it records the process's threads and resident memory, and whether
the freed copy's library is still mapped. Prints one JSON object on stdout.
"""

import ctypes
import json
import os
import shutil
import sys
import tempfile
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

# Two steps to these loads after initialisation at the start values (case A46I8V-M-10).
STEP_LOADS = [{"Fn": 16.4e3, "Ft": 16.4e3 * 0.5, "a": 20e-6}, {"Fn": 9.3e3, "Ft": 9.3e3 * 0.55, "a": 10e-6}]


def threads():
    return len(os.listdir("/proc/self/task"))


def resident_mib():
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


class MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in
                ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks",
                 "keepcost")]


def heap_in_use_mib():
    """Bytes the C heap has handed out and not had back (glibc's mallinfo2: all arenas and
    mmapped blocks), in MiB; None without mallinfo2 (glibc < 2.33)."""
    libc = ctypes.CDLL(None)
    if not hasattr(libc, "mallinfo2"):
        return None
    libc.mallinfo2.restype = MallInfo2
    info = libc.mallinfo2()
    return (info.uordblks + info.hblkhd) / 2**20


def next_thread_key():
    """The pthread key a new pthread_key_create gets (deleted again): keys are handed out
    lowest free first, so this counts the keys held in the process."""
    libc = ctypes.CDLL(None)
    key = ctypes.c_uint()
    if libc.pthread_key_create(ctypes.byref(key), None) != 0:
        raise RuntimeError("pthread_key_create failed: the process has no key left")
    libc.pthread_key_delete(key)
    return key.value


def mapped(folder):
    """Whether any file under `folder` is mapped into this process."""
    with open("/proc/self/maps") as maps:
        return any(folder in line for line in maps)


class Copy:
    """One fresh copy of the FMU: extracted into its own folder, loaded, one instance."""

    def __init__(self, fmu, description, parent):
        self.folder = tempfile.mkdtemp(prefix="copy-", dir=parent)
        extract(fmu, unzipdir=self.folder)
        self.slave = FMU2Slave(
            guid=description.guid,
            unzipDirectory=self.folder,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName="long-process",
        )
        self.slave.instantiate()
        vrs = {v.name: v.valueReference for v in description.modelVariables}
        self.lc = vrs["lc"]
        self.converged = vrs["converged"]
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        t = 0.0
        for loads in STEP_LOADS:
            self.slave.setReal([vrs[name] for name in loads], list(loads.values()))
            self.slave.doStep(t, 1.0)
            t += 1.0
        self.outputs = (self.slave.getReal([self.lc])[0], bool(self.slave.getBoolean([self.converged])[0]))

    def free(self):
        """Frees the instance, unloads the library, removes the folder; whether the library
        was still mapped after the unload."""
        self.slave.terminate()
        self.slave.freeInstance()  # fmi2FreeInstance, then fmpy's freeLibrary (dlclose)
        still_mapped = mapped(self.folder)
        shutil.rmtree(self.folder)
        return still_mapped


def main():
    fmu, loads = sys.argv[1], int(sys.argv[2])
    description = read_model_description(fmu)
    parent = tempfile.mkdtemp(prefix="gc-long-process-")
    started = time.monotonic()
    try:
        before = {"threads": threads(), "resident_mib": resident_mib(), "heap_in_use_mib": heap_in_use_mib(), "next_thread_key": next_thread_key()}
        first = Copy(fmu, description, parent)
        live_threads = threads()
        first_mapped = first.free()
        level = {"threads": threads(), "resident_mib": resident_mib(), "heap_in_use_mib": heap_in_use_mib(), "next_thread_key": next_thread_key()}
        outputs = {first.outputs}
        samples, still_mapped = [], int(first_mapped)
        previous = None
        for k in range(1, loads + 1):
            current = Copy(fmu, description, parent)
            outputs.add(current.outputs)
            if previous is not None:
                still_mapped += previous.free()
            previous = current
            # One copy is loaded here, with its instance alive.
            samples.append({"load": k, "threads": threads(), "resident_mib": resident_mib(), "heap_in_use_mib": heap_in_use_mib(), "next_thread_key": next_thread_key()})
        still_mapped += previous.free()
        end = {"threads": threads(), "resident_mib": resident_mib(), "heap_in_use_mib": heap_in_use_mib(), "next_thread_key": next_thread_key()}
    finally:
        shutil.rmtree(parent, ignore_errors=True)
    print(json.dumps({
        "loads": loads,
        "seconds": time.monotonic() - started,
        "before_first_load": before,
        "threads_with_one_instance_of_the_first_copy": live_threads,
        "after_first_load": level,
        "after_last_free": end,
        "with_one_copy_alive": samples,
        "copies_still_mapped_after_unload": still_mapped,
        "distinct_outputs": [list(o) for o in outputs],
    }))


if __name__ == "__main__":
    main()
