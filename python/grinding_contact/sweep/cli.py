"""scripts/sweep: run a parameter study of GrindingContact.fmu on Dask.

    scripts/sweep STUDY.toml|STUDY.csv [--out FILE.csv] [--workers N | --scheduler tcp://HOST:PORT]
                  [--fmu PATH] [--no-plot] [--no-progress]

A study is a list of points; a point gives values to FMU parameters and inputs, by their FMU
names (SI values, as the FMU takes them), plus two shorthands:

- `dressing`: C, M or F (or coarse, medium, fine), the paper's dressing conditions as the
  validation cases give them in data/validation_cases.csv: it sets a_d, f_d and u_d;
- `mu`: the force ratio, it sets Ft = mu * Fn.

Every name and value is checked against the FMU's own modelDescription.xml (causality, type,
declared min/max, enumeration items) before anything runs; a bad study is refused with the
point, the variable, the value and the allowed range.

The points that share every parameter form a group: one FMU instance on one worker, built once
(the random wheels are built at initialisation), steps through the loads of its points, one
fmi2DoStep per point, each at its own communication point (t = k, step 1 s). Every output is
read after the point's step; the outputs are a function of the parameters and loads only, so a
point's row does not depend on its group or order.

Output: one row per point (the study's values, every FMU parameter and input as the instance
holds them, every output, the group's initialisation time, the point's step time, the FMU's
content digest, the worker, the FMU's warnings, the error message of a failed point), written atomically (temporary file + os.replace) to the
CSV after every finished group, and to Parquet beside it if pyarrow is installed; a summary
table on stdout; a plot of l_c against F_n' per wheel and dressing with the ensemble spread
lcStd (PNG beside the CSV). Rerunning a study skips the points the CSV already holds without an
error from the same FMU (resume); failed points are run again.

Where it runs: by default a LocalCluster with one single-threaded worker per core (RAYON_NUM_THREADS
= 1 in each, so the workers do not compete for the cores); with --scheduler an existing Dask
cluster. The FMU reaches the workers by upload (distributed's UploadFile worker plugin, as
Client.upload_file uses it), not by a shared path.
docs/SWEEP.md says more.
"""

import argparse
import logging
import os
import pathlib
import sys
import time

from ..paths import FMU_DEFAULT, ROOT
from .cluster import run_study
from .report import plot, summary
from .study import StudyError, groups_of, load_study
from .table import read_output


def main(argv=None):
    parser = argparse.ArgumentParser(prog="scripts/sweep", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="\n\n".join(__doc__.split("\n\n")[1:4]))
    parser.add_argument("study", type=pathlib.Path, help="study file (.toml or .csv)")
    parser.add_argument("--out", type=pathlib.Path,
                        help="output CSV (default: target/sweep/STUDY.csv); the plot and Parquet go beside it")
    parser.add_argument("--fmu", type=pathlib.Path,
                        default=pathlib.Path(os.environ.get("GRINDING_CONTACT_FMU", FMU_DEFAULT)),
                        help="the FMU (default: $GRINDING_CONTACT_FMU or target/fmu/GrindingContact.fmu)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786")
    where.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                       help="workers of the LocalCluster (default: one per core, %(default)s here)")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG plot")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers {args.workers}: allowed 1 or more")
    if not args.fmu.is_file():
        raise SystemExit(f"sweep: {args.fmu} not found: pack it (scripts/test-fmu or package-fmu) or give --fmu")
    out = args.out or ROOT / "target" / "sweep" / f"{args.study.stem}.csv"
    try:
        variables, points = load_study(args.study, args.fmu)
    except StudyError as e:
        print(f"sweep: study refused: {e}", file=sys.stderr)
        return 2
    groups = groups_of(points, variables)
    if any("Fn" in p["values"] and "Ft" not in p["values"] for p in points):
        print(f"sweep: note: points that set Fn but neither Ft nor mu keep the FMU's Ft = "
              f"{variables.all['Ft'].start} N/m", flush=True)
    print(f"sweep: {len(points)} points in {len(groups)} groups (one FMU instance each) from {args.study}",
          flush=True)

    from distributed import Client, LocalCluster

    start = time.monotonic()
    if args.scheduler:
        client = Client(args.scheduler, timeout="30s")
        cluster = None
        workers = len(client.scheduler_info()["workers"])
        print(f"sweep: on the cluster at {args.scheduler} ({workers} workers)", flush=True)
        if workers == 0:
            print("sweep: the cluster has no worker yet: the points wait for one (Ctrl-C stops)", flush=True)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.CRITICAL,
                               env={"RAYON_NUM_THREADS": "1"})
        client = Client(cluster)
        print(f"sweep: on a LocalCluster of {args.workers} workers", flush=True)
    try:
        rows = run_study(client, args.fmu, variables, points, out, progress=not args.no_progress)
    except KeyboardInterrupt:
        kept = len(read_output(out)[1])
        print(f"sweep: interrupted: {kept} rows in {out}; the same command resumes", file=sys.stderr)
        return 130
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.monotonic() - start
    keys = {p["key"] for p in points}
    mine = [r for r in rows if r.get("key") in keys]
    failed = [r for r in mine if r.get("error")]
    print(summary(mine, variables))
    if not args.no_plot:
        png = out.with_name(out.stem + "_lc_vs_Fn.png")
        if plot(mine, variables, png, f"{args.study.name}: contact length"):
            print(f"sweep: plot {png}")
    print(f"sweep: {len(mine)} rows ({len(failed)} failed) in {elapsed:.1f} s -> {out}"
          + (" (+ .parquet)" if out.with_suffix(".parquet").is_file() else " (no pyarrow: no Parquet)"),
          flush=True)
    return 1 if failed else 0

