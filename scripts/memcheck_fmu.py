"""The FMU under valgrind memcheck (scripts/memcheck runs it).

`simulate FMU`: one short fmpy simulation (one wheel of the narrow test slice, three steps with a
step change of the loads), then one instance driven by hand through the FMU-state functions
(get, serialise, deserialise, set, free), then the library is unloaded.

`report XML JSON`: reads valgrind's XML report and counts the errors by kind, all of them and
those with a frame in the FMU's shared library; writes the counts to JSON, prints them, and
exits 1 if any invalid read or write, use of uninitialised memory or definite leak is the
FMU's.
"""

import json
import sys
import xml.etree.ElementTree as ET

# One wheel of a narrow, shallow slice of a 100 mm wheel: builds in about half a second natively.
PARAMETERS = {"nWheels": 1, "b_s": 1.4e-3, "h_s": 1.4e-3, "d_s": 0.1}


def simulate(path):
    import numpy as np
    from fmpy import simulate_fmu

    from grinding_contact.driver import Model

    loads = np.array([(0, 9.3e3, 5115, 10e-6), (1, 9.3e3, 5115, 10e-6), (1, 16.4e3, 8200, 20e-6), (3, 16.4e3, 8200, 20e-6)],
                     dtype=[("time", float), ("Fn", float), ("Ft", float), ("a", float)])
    result = simulate_fmu(path, stop_time=3, output_interval=1, input=loads, start_values=PARAMETERS,
                          output=["lc", "deltaMax", "Nc", "converged"])
    print("simulate_fmu:", [(float(r["time"]), float(r["lc"])) for r in result], flush=True)

    model = Model(path)
    slave = model.new("memcheck")
    model.initialise(slave, PARAMETERS)
    slave.doStep(0, 1)
    state = slave.getFMUstate()
    data = slave.serializeFMUstate(state)
    restored = slave.deSerializeFMUstate(data)
    slave.setFMUstate(restored)
    slave.doStep(1, 1)
    print("state round trip: lc =", model.get(slave, ["lc"])["lc"], f"({len(data)} bytes)", flush=True)
    slave.freeFMUstate(restored)
    slave.freeFMUstate(state)
    slave.terminate()
    slave.freeInstance()
    slave.freeLibrary()


# Error kinds that are failures when the FMU's library is on the stack.
FAILING = {"InvalidRead", "InvalidWrite", "InvalidFree", "MismatchedFree", "UninitCondition", "UninitValue",
           "SyscallParam", "Overlap", "Leak_DefinitelyLost"}


def report(xml_path, json_path):
    root = ET.parse(xml_path).getroot()
    everything, fmu = {}, {}
    first = {}
    for error in root.iter("error"):
        kind = error.findtext("kind")
        everything[kind] = everything.get(kind, 0) + 1
        objects = [f.findtext("obj") or "" for f in error.iter("frame")]
        if any("GrindingContact" in o for o in objects):
            fmu[kind] = fmu.get(kind, 0) + 1
            if kind not in first:
                what = error.findtext("what") or error.findtext("xwhat/text") or ""
                frames = [f"{f.findtext('fn')} ({(f.findtext('file') or f.findtext('obj') or '?')}:{f.findtext('line') or ''})"
                          for f in error.iter("frame")][:12]
                first[kind] = {"what": what, "stack": frames}
    leaks = {}
    for error in root.iter("error"):
        kind = error.findtext("kind")
        if kind.startswith("Leak_"):
            leaked = error.find("xwhat/leakedbytes")
            leaks[kind] = leaks.get(kind, 0) + int(leaked.text if leaked is not None else 0)
    failing = {k: v for k, v in fmu.items() if k in FAILING}
    summary = {"errors_by_kind": everything, "errors_with_an_fmu_frame": fmu, "leaked_bytes_by_kind": leaks,
               "failing": failing, "first_of_each_fmu_kind": first}
    with open(json_path, "w") as f:
        json.dump(summary, f, indent=2)
    print("memcheck: errors by kind (all):", everything or "none")
    print("memcheck: errors with a frame in GrindingContact.so:", fmu or "none")
    print("memcheck: leaked bytes by kind (all):", leaks or "none")
    if failing:
        print("memcheck: FAILED, the FMU's:", failing)
        for kind, e in first.items():
            print(f"  {kind}: {e['what']}")
            for frame in e["stack"]:
                print("      ", frame)
        sys.exit(1)
    print("memcheck: no invalid read or write, no uninitialised use, no definite leak in the FMU")


if __name__ == "__main__":
    if sys.argv[1] == "simulate":
        simulate(sys.argv[2])
    else:
        report(sys.argv[2], sys.argv[3])
