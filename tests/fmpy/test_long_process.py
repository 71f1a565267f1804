"""A long study in one process: the FMU loaded anew from a fresh folder at every run, as
fmpy's simulate_fmu does in a user's loop, leaves nothing behind per load (long_process.py)."""

import json
import os
import pathlib
import subprocess
import sys

from conftest import FMU_PATH, skip_or_fail, target_dir

HERE = pathlib.Path(__file__).resolve().parent
# GC_LONG_PROCESS_LOADS raises the count for a longer run (docs/ROBUSTNESS.md).
LOADS = int(os.environ.get("GC_LONG_PROCESS_LOADS", "200"))
# Bounds on the growth from the level after the first load to the end [MiB]. Measured with 200
# loads: resident memory +5 to +7, the heap in use +3.4 (docs/ROBUSTNESS.md); a copy that
# stayed mapped would cost about 4 MiB resident each, a thread left per load 200 threads.
RESIDENT_GROWTH_MIB = 20.0
HEAP_GROWTH_MIB = 8.0


def test_fresh_copies_loaded_and_freed_in_one_process_leave_no_thread_mapping_or_memory_behind():
    child = subprocess.run([sys.executable, str(HERE / "long_process.py"), str(FMU_PATH), str(LOADS)],
                           capture_output=True, text=True, timeout=60 + 10 * LOADS, cwd=HERE)
    assert child.returncode == 0, child.stdout + child.stderr
    run = json.loads(child.stdout)
    out = target_dir() / "robustness"
    out.mkdir(parents=True, exist_ok=True)
    (out / "long_process.json").write_text(json.dumps(run, indent=1))

    first, end = run["after_first_load"], run["after_last_free"]
    # Every freed copy was unmapped: no thread, no thread-local destructor of it was left.
    assert run["copies_still_mapped_after_unload"] == 0
    # One live instance holds its workers; after each free exactly one instance lives.
    live = run["threads_with_one_instance_of_the_first_copy"]
    assert live > first["threads"]
    assert [s["threads"] for s in run["with_one_copy_alive"]] == [live] * LOADS
    assert end["threads"] == first["threads"] == run["before_first_load"]["threads"]
    # No pthread key (of the process's 1,024) taken per copy.
    assert end["next_thread_key"] == first["next_thread_key"]
    assert end["resident_mib"] - first["resident_mib"] < RESIDENT_GROWTH_MIB, run
    # Every copy computed the same balanced state, converged.
    assert len(run["distinct_outputs"]) == 1 and run["distinct_outputs"][0][1] is True
    # Last, as it may not run here: the heap in use is read with glibc's mallinfo2.
    if first["heap_in_use_mib"] is None:
        skip_or_fail("the C library has no mallinfo2 (glibc >= 2.33) to measure the heap in use")
    assert end["heap_in_use_mib"] - first["heap_in_use_mib"] < HEAP_GROWTH_MIB, run
