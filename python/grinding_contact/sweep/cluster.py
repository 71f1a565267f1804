"""The sweep on a Dask client: the FMU uploaded to the workers, one task per group, the output
rewritten after every finished group, the points the output already holds skipped (resume)."""

import hashlib
import pathlib
import shutil
import sys
import tempfile
import time
import uuid

from . import worker
from .study import groups_of
from .table import columns_of, read_output, row_cells, write_output


def fmu_digest(fmu):
    """The first 12 hex digits of the FMU's SHA-256: which FMU a row comes from."""
    return hashlib.sha256(pathlib.Path(fmu).read_bytes()).hexdigest()[:12]


def stage_fmu(fmu, directory):
    """A copy of the FMU named after its content, so that a worker never takes an older upload
    of the same name for it."""
    digest = fmu_digest(fmu)
    staged = pathlib.Path(directory) / f"{pathlib.Path(fmu).stem}-{digest}.fmu"
    shutil.copyfile(fmu, staged)
    return staged


def run_study(client, fmu, variables, points, out, progress=True, say=print):
    """Runs the points not yet in `out` on `client`; writes `out` after every finished group.
    Returns the rows of the output (study order, then rows of other studies kept)."""
    import cloudpickle
    from distributed import as_completed

    from .. import driver

    # By value: a worker needs fmpy, dask and distributed, not this package.
    for module in (worker, driver):
        cloudpickle.register_pickle_by_value(module)

    old_columns, old_rows = read_output(out)
    digest = fmu_digest(fmu)
    # Finished: a row without error from this very FMU (another FMU may answer otherwise).
    done = {r["key"]: r for r in old_rows if r.get("key") and not r.get("error") and r.get("fmu") == digest}
    todo = [p for p in points if p["key"] not in done]
    if len(todo) < len(points):
        say(f"sweep: resuming: {len(points) - len(todo)} of {len(points)} points already in {out}, "
            f"{len(todo)} to run")
    other_fmu = sum(1 for r in old_rows if r.get("key") in {p["key"] for p in todo} and not r.get("error"))
    if other_fmu:
        say(f"sweep: {other_fmu} rows of {out} come from another FMU than {fmu} ({digest}): run again")
    columns = columns_of(points, variables, old_columns)
    by_key = {p["key"]: p for p in points}
    results = {}

    def rows():
        study = []
        for p in points:
            if p["key"] in results:
                study.append(results[p["key"]])
            elif p["key"] in done:
                study.append({**done[p["key"]], "point": str(p["point"])})
        keys = {p["key"] for p in points}
        others = [r for r in old_rows if r.get("key") not in keys]
        return study + others

    if not todo:
        write_output(out, columns, rows(), variables)
        return rows()
    groups = groups_of(todo, variables)
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="sweep-") as staging:
        staged = stage_fmu(fmu, staging)
        # What Client.upload_file does, under a name of our own: a worker that joins later (or
        # replaces a dead one) gets the file too, and sweeps of the same FMU on a long-lived
        # cluster replace one plugin instead of piling up copies.
        from distributed.diagnostics.plugin import UploadFile

        client.register_plugin(UploadFile(str(staged), load=False), name=f"grinding-contact-{staged.stem}")
        futures = {}
        for params, members in groups:
            payload = [{"key": p["key"], "values": p["values"]} for p in members]
            future = client.submit(worker.run_group, staged.name, params, payload, pure=False,
                                   key=f"sweep-group-{uuid.uuid4().hex[:12]}")
            futures[future] = members
        from tqdm import tqdm

        bar = tqdm(total=len(todo), unit="point", desc="sweep", disable=not progress, file=sys.stderr,
                   dynamic_ncols=True)
        try:
            for future in as_completed(futures):
                members = futures[future]
                try:
                    group_rows = future.result()
                except Exception as e:  # the group's worker died too often (KilledWorker), ...
                    group_rows = [{"key": p["key"], "values": {}, "outputs": {}, "initTime": None, "initCpuTime": None,
                                   "stepTime": None, "worker": "", "error": f"{type(e).__name__}: {e}"}
                                  for p in members]
                for r in group_rows:
                    results[r["key"]] = row_cells(by_key[r["key"]], {**r, "fmu": digest})
                write_output(out, columns, rows(), variables)
                bar.update(len(members))
        finally:
            bar.close()
    elapsed = time.monotonic() - started
    workers = len(client.scheduler_info()["workers"])
    say(f"sweep: ran {len(todo)} points ({len(groups)} groups) in {elapsed:.1f} s on {workers} workers: "
        f"{len(todo) / elapsed:.3f} points/s", flush=True)
    return rows()
