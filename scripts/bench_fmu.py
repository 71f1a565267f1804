#!/usr/bin/env python3
"""Times GrindingContact.fmu through fmpy as a host drives it (docs/BENCHMARKS.md): the
initialisation of one validation case (the ensemble's wheels are built there) cold (an empty
cache), with the packings cached (the built wheels' entries removed: every wheel factored),
and warm (one more instance on the same cache, as a study that re-instantiates the FMU has
it: packings and built wheels read), then
fmi2DoStep with changed inputs (Fn alternating by +-1%, so every step is a new balanced state)
and with unchanged inputs (the same values set again before each step). Each figure is the
wall time of the fmpy call alone (time.perf_counter around it), so it includes the ctypes
call, a few microseconds. Prints the figures and writes them as JSON. Figures, never
assertions.

Run by scripts/bench; alone: .venv/bin/python scripts/bench_fmu.py [--case NAME] [--steps N]
[--wheels N] [--json PATH] (case-values and the FMU must be built and packed).
"""

import argparse
import json
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from grinding_contact.driver import Model
from grinding_contact.paths import FMU_DEFAULT
from grinding_contact.validation import case_values


def summary(seconds):
    ms = sorted(s * 1e3 for s in seconds)
    return {
        "median_ms": statistics.median(ms),
        "p90_ms": ms[int(0.9 * (len(ms) - 1))],
        "max_ms": ms[-1],
        "steps": len(ms),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="A46I8V-M-10")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--fmu", default=str(FMU_DEFAULT))
    parser.add_argument("--wheels", type=int, help="nWheels (default: the case's)")
    parser.add_argument("--json")
    parser.add_argument("--warm-instance", metavar="CACHE",
                        help="only initialise one instance on this cache; print its time and this "
                             "process's peak memory as JSON")
    args = parser.parse_args()

    values = case_values(args.case)
    if args.wheels:
        values["parameters"]["nWheels"] = args.wheels
    model = Model(pathlib.Path(args.fmu))
    outputs = [model.vr(name) for name in values["outputs"]
               if name in model.variables and model.variables[name].type == "Real"]

    def initialise(cache):
        start = time.perf_counter()
        slave = model.new("bench")
        slave.setupExperiment(startTime=0.0)
        model.set(slave, dict(values["parameters"], packingCache=cache))
        model.set(slave, values["inputs"])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        return slave, time.perf_counter() - start

    if args.warm_instance:
        slave, seconds = initialise(args.warm_instance)
        slave.terminate()
        slave.freeInstance()
        # VmHWM, this process image's own peak (ru_maxrss would carry the parent's across exec).
        status = pathlib.Path("/proc/self/status").read_text().splitlines()
        peak = next(int(line.split()[1]) / 1024.0 for line in status if line.startswith("VmHWM:"))
        print(json.dumps({"initialisation_s": seconds, "peak_rss_mib": peak}))
        return

    with tempfile.TemporaryDirectory(prefix="gc-bench-cache-") as cache:
        slave, cold_s = initialise(cache)
        slave.terminate()
        slave.freeInstance()
        # The packings stay, the built wheels go: every wheel is factored again.
        for entry in pathlib.Path(cache).glob("*.gcmodel"):
            entry.unlink()
        slave, packings_warm_s = initialise(cache)
        slave.terminate()
        slave.freeInstance()
        # A warm instance alone in a fresh process: its own peak resident memory.
        warm = subprocess.run(
            [sys.executable, __file__, "--case", args.case, "--fmu", args.fmu, "--warm-instance", cache]
            + (["--wheels", str(args.wheels)] if args.wheels else []),
            check=True, capture_output=True, text=True)
        warm_process = json.loads(warm.stdout)
        slave, initialisation_s = initialise(cache)
    set_values = lambda loads: model.set(slave, loads)  # noqa: E731

    inputs = dict(values["inputs"])
    fn, ft = inputs["Fn"], inputs["Ft"]
    t, h = 0.0, 1e-3
    changed, unchanged, get_outputs = [], [], []
    for k in range(args.steps):
        factor = 1.01 if k % 2 == 0 else 0.99
        set_values({"Fn": fn * factor, "Ft": ft * factor})
        start = time.perf_counter()
        status = slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        changed.append(time.perf_counter() - start)
        t += h
        start = time.perf_counter()
        slave.getReal(outputs)
        get_outputs.append(time.perf_counter() - start)
        set_values({"Fn": fn * factor, "Ft": ft * factor})
        start = time.perf_counter()
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        unchanged.append(time.perf_counter() - start)
        t += h
    slave.terminate()
    slave.freeInstance()

    figures = {
        "case": args.case,
        "wheels": values["parameters"].get("nWheels"),
        "initialisation_cold_s": cold_s,
        "initialisation_packings_warm_s": packings_warm_s,
        "initialisation_s": initialisation_s,
        "do_step_changed": summary(changed),
        "do_step_unchanged": summary(unchanged),
        "get_real_outputs": summary(get_outputs),
        "outputs_read": len(outputs),
        # This process's peak resident memory over its instances, one after the other (a
        # factoring one's); then a warm instance in a process of its own.
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "initialisation_warm_process_s": warm_process["initialisation_s"],
        "peak_rss_warm_process_mib": warm_process["peak_rss_mib"],
        "last_status": int(status) if status is not None else None,
    }
    print(f"FMU {args.case} ({figures['wheels']} wheels): initialisation {cold_s:.2f} s cold, "
          f"{packings_warm_s:.2f} s with the packings cached, "
          f"{initialisation_s:.2f} s warm (packings and built wheels cached); "
          f"peak resident memory {figures['peak_rss_mib']:.0f} MiB; a warm instance alone in a "
          f"new process: {figures['initialisation_warm_process_s']:.2f} s, "
          f"{figures['peak_rss_warm_process_mib']:.0f} MiB")
    for name in ("do_step_changed", "do_step_unchanged", "get_real_outputs"):
        f = figures[name]
        print(f"  {name:<18} median {f['median_ms']:.3f} ms, p90 {f['p90_ms']:.3f} ms, "
              f"max {f['max_ms']:.3f} ms over {f['steps']} calls")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
