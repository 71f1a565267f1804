#!/usr/bin/env python3
"""Times GrindingContact.fmu through fmpy as a host drives it (docs/BENCHMARKS.md): the
initialisation of one validation case (the ensemble's wheels are built there) cold (an empty
packing cache) and warm (a second instance on the same cache, as a study that re-instantiates
the FMU has it), then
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
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "fmpy"))
from validate_fmu import FMU_DEFAULT, case_values  # noqa: E402
from conftest import Model  # noqa: E402  (the fmpy tests' helpers: instantiate, set values)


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

    with tempfile.TemporaryDirectory(prefix="gc-bench-cache-") as cache:
        slave, cold_s = initialise(cache)
        slave.terminate()
        slave.freeInstance()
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
        "initialisation_s": initialisation_s,
        "do_step_changed": summary(changed),
        "do_step_unchanged": summary(unchanged),
        "get_real_outputs": summary(get_outputs),
        "outputs_read": len(outputs),
        # This process's peak resident memory: the two instances, one after the other.
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "last_status": int(status) if status is not None else None,
    }
    print(f"FMU {args.case} ({figures['wheels']} wheels): initialisation {cold_s:.2f} s cold, "
          f"{initialisation_s:.2f} s warm (packings from the cache); "
          f"peak resident memory {figures['peak_rss_mib']:.0f} MiB")
    for name in ("do_step_changed", "do_step_unchanged", "get_real_outputs"):
        f = figures[name]
        print(f"  {name:<18} median {f['median_ms']:.3f} ms, p90 {f['p90_ms']:.3f} ms, "
              f"max {f['max_ms']:.3f} ms over {f['steps']} calls")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
