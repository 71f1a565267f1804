"""scripts/sweep: a study on a LocalCluster and on a real scheduler with two worker
processes gives exactly the rows of direct FMU runs, a killed worker's group is retried, an
interrupted sweep resumes without rerunning what it finished, a bad study is refused before
anything runs.

The study: 4 points (2 seeds x 2 loads, nWheels 1, a small slice so a wheel builds in about
2 s) in 2 groups, plus one point whose wheel designation the FMU refuses and one that cannot
converge (10 explicit time steps). The direct runs are one fresh instance per point, driven by
conftest's Model, with the dressing shorthand written out by hand: the rows must not depend on
the grouping, the cluster or the shorthand.
"""

import csv
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import pytest

from conftest import FMU_PATH, ROOT
from grinding_contact.sweep import study as sweep_study

SWEEP = ROOT / "scripts" / "sweep"
DASK = pathlib.Path(sys.executable).parent / "dask"
# Every wait is on an event (a process exits, a worker is seen busy, a row is written); this
# only guards against a hang, generous so that a slow machine never fails a test on time alone
# [s]. GC_HANG_GUARD sets another.
HANG_GUARD = float(os.environ.get("GC_HANG_GUARD", "1800"))

STUDY = """
[fixed]
nWheels = 1
h_s = 0.003
b_s = 0.0015
mu = 0.5
a = 10e-6

[grid]
wheel = "A46I8V"
dressing = "medium"
seed = [1, 2]
Fn = [9.3e3, 16.4e3]

[[points]]
wheel = "Z46I8V"
dressing = "M"
Fn = 9.3e3

[[points]]
wheel = "A46I8V"
dressing = "M"
solver = "explicit"
maxSteps = 10
Fn = 9.3e3
"""
# The medium dressing of data/validation_cases.csv in SI, written out for the direct runs.
MEDIUM = {"a_d": 20e-6, "f_d": 0.4e-3, "u_d": 2.0}
GOOD = [{"seed": seed, "Fn": fn} for seed in (1, 2) for fn in (9.3e3, 16.4e3)]
# Ten explicit time steps cannot balance the wheel: a row, converged false, with the warning.
UNCONVERGED = {"seed": 1, "Fn": 9.3e3, "solver": 2, "maxSteps": 10}
BAD_WHEEL_MESSAGE = 'abrasive "Z" is invalid'
UNCONVERGED_MESSAGE = "fmi2DoStep: the equilibrium did not reach the tolerance"


def point_values(seed, fn, **extra):
    parameters = {"nWheels": 1, "h_s": 0.003, "b_s": 0.0015, "wheel": "A46I8V", "seed": seed, **MEDIUM, **extra}
    loads = {"Fn": fn, "Ft": 0.5 * fn, "a": 10e-6}
    return parameters, loads


def direct_key(seed, fn, solver=1):
    return (int(seed), float(fn), int(solver))


@pytest.fixture(scope="module")
def direct(model):
    """{(seed, Fn): outputs} of one fresh instance per point."""
    out = {}
    for p in GOOD + [UNCONVERGED]:
        extra = {k: v for k, v in p.items() if k not in ("seed", "Fn")}
        parameters, loads = point_values(p["seed"], p["Fn"], **extra)
        slave = model.new(f"direct-{p['seed']}-{p['Fn']}")
        model.initialise(slave, parameters, loads)
        out[direct_key(p["seed"], p["Fn"], p.get("solver", 1))] = model.get(slave)
        slave.terminate()
        slave.freeInstance()
    return out


def cell_value(model, name, cell):
    v = model.variables[name]
    if v.type == "Real":
        return float(cell)
    if v.type in ("Integer", "Enumeration"):
        return int(cell)
    if v.type == "Boolean":
        return {"true": True, "false": False}[cell]
    return cell


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_rows(model, direct, rows):
    """The 4 good rows and the unconverged one equal the direct runs in every output, bit for
    bit; the unconverged one and the bad point have rows with the FMU's message."""
    assert len(rows) == 6, [r["point"] for r in rows]
    good = [r for r in rows if r["wheel"] == "A46I8V"]
    bad = [r for r in rows if r["wheel"] == "Z46I8V"]
    assert len(good) == 5 and len(bad) == 1
    for r in good:
        assert r["error"] == ""
        reference = direct[direct_key(r["seed"], r["Fn"], r["solver"])]
        got = {name: cell_value(model, name, r[name]) for name in model.outputs}
        differ = {k: (got[k], reference[k]) for k in model.outputs if got[k] != reference[k]}
        assert not differ, f"point {r['point']}: {differ}"
        # The instance held the dressing the shorthand stands for, and Ft = mu Fn.
        for name, value in MEDIUM.items():
            assert float(r[name]) == value, (name, r[name])
        assert float(r["Ft"]) == 0.5 * float(r["Fn"])
        assert r["dressing"] == "M"
    unconverged = [r for r in good if r["solver"] == "2"]
    assert len(unconverged) == 1 and unconverged[0]["converged"] == "false"
    assert UNCONVERGED_MESSAGE in unconverged[0]["warning"], unconverged[0]["warning"]
    assert all(r["warning"] == "" for r in good if r["solver"] == "1")
    assert BAD_WHEEL_MESSAGE in bad[0]["error"], bad[0]["error"]
    assert bad[0]["lc"] == ""


def run_sweep(*args, env=None, check_rc=None):
    environment = dict(os.environ, GRINDING_CONTACT_FMU=str(FMU_PATH), **(env or {}))
    result = subprocess.run([sys.executable, str(SWEEP), *map(str, args), "--no-progress"], env=environment,
                            capture_output=True, text=True, timeout=HANG_GUARD)
    if check_rc is not None:
        assert result.returncode == check_rc, result.stdout + result.stderr
    return result


@pytest.fixture()
def study(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    return path


def test_sweep_on_a_two_worker_local_cluster_gives_the_rows_of_direct_runs(model, direct, study, tmp_path):
    out = tmp_path / "out" / "rows.csv"
    result = run_sweep(study, "--workers", "2", "--out", out, check_rc=1)  # 1: a point failed
    assert "6 points in 4 groups" in result.stdout
    assert "LocalCluster of 2 workers" in result.stdout
    check_rows(model, direct, read_rows(out))
    png = out.with_name("rows_lc_vs_Fn.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The summary table names the varied columns in display units.
    assert "Fn [N/mm]" in result.stdout and "lc [mm]" in result.stdout
    assert not list(out.parent.glob("*.tmp")), "a temporary file of the atomic write was left"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(process):
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


def test_sweep_on_a_scheduler_and_two_worker_processes_retries_a_killed_worker(model, direct, study, tmp_path):
    from distributed import Client

    address = f"tcp://127.0.0.1:{free_port()}"
    logs = tmp_path / "logs"
    logs.mkdir()
    processes = []

    # The workers cache their wheels in a directory of their own, empty at the start: the direct
    # runs have filled the pass's cache with these wheels, and a worker that read them from there
    # would be killed while reading, not while building a wheel.
    worker_cache = tmp_path / "worker-cache"

    def start(name, *args):
        log = open(logs / f"{name}.log", "w")
        processes.append(subprocess.Popen([str(DASK), *args], stdout=log, stderr=subprocess.STDOUT,
                                          env=dict(os.environ, RAYON_NUM_THREADS="1",
                                                   GRINDING_CONTACT_CACHE=str(worker_cache))))

    client = sweep = None
    try:
        start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
              "--no-dashboard")
        for i in range(2):
            start(f"worker{i}", "worker", address, "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                  "--local-directory", str(tmp_path / f"worker{i}"), "--death-timeout", "60")
        client = Client(address, timeout=f"{HANG_GUARD}s")
        client.wait_for_workers(2, timeout=HANG_GUARD)

        out = tmp_path / "rows.csv"
        environment = dict(os.environ, GRINDING_CONTACT_FMU=str(FMU_PATH))
        sweep = subprocess.Popen([sys.executable, str(SWEEP), str(study), "--scheduler", address, "--out", str(out),
                                  "--no-progress"], env=environment, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True)
        # Kill the worker process (its nanny starts a new one) while it builds a group's wheel
        # (a group starts with its wheel's build, from an empty cache: about 2 s).
        killed = None
        deadline = time.monotonic() + HANG_GUARD
        while killed is None and time.monotonic() < deadline and sweep.poll() is None:
            busy = [w for w, keys in client.processing().items() if any("sweep-group" in str(k) for k in keys)]
            if busy:
                pids = client.run(os.getpid, workers=[busy[0]])
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed = busy[0]
            else:
                time.sleep(0.05)
        assert killed, "no worker was seen running a group of the sweep"
        output, _ = sweep.communicate(timeout=HANG_GUARD)
        assert sweep.returncode == 1, output  # 1: the bad point failed, nothing else
        assert f"on the cluster at {address} (2 workers)" in output
        rows = read_rows(out)
        check_rows(model, direct, rows)
        # Every group ran to the end on a live worker: the killed one finished none.
        assert killed not in {r["worker"] for r in rows}, (killed, [r["worker"] for r in rows])
        assert {r["worker"] for r in rows if r["wheel"] == "A46I8V"} <= set(client.scheduler_info()["workers"])
    finally:
        if sweep is not None and sweep.poll() is None:
            sweep.kill()
            sweep.wait(timeout=10)
        if client is not None:
            client.close()
        for p in reversed(processes):  # workers first, then the scheduler
            stop(p)


def test_an_interrupted_sweep_resumes_without_running_its_finished_points_again(model, direct, study, tmp_path):
    out = tmp_path / "rows.csv"
    environment = dict(os.environ, GRINDING_CONTACT_FMU=str(FMU_PATH))
    first = subprocess.Popen([sys.executable, str(SWEEP), str(study), "--workers", "1", "--out", str(out),
                              "--no-progress", "--no-plot"], env=environment, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    finished = []
    try:
        deadline = time.monotonic() + HANG_GUARD
        while time.monotonic() < deadline and first.poll() is None:
            if out.is_file():
                finished = [r for r in read_rows(out) if r["error"] == ""]
                if finished:
                    break
            time.sleep(0.02)
    finally:
        # SIGKILL to the whole session: the sweep and its LocalCluster, no chance to clean up.
        try:
            os.killpg(first.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        first.wait(timeout=30)
    assert 0 < len(finished) < 5, f"the first run was not interrupted mid-way: {len(finished)} good rows"
    # The interrupted file is whole: complete rows only, each a finished point.
    interrupted = read_rows(out)
    assert all(r["lc"] != "" for r in interrupted if r["error"] == "")

    result = run_sweep(study, "--workers", "1", "--out", out, "--no-plot", check_rc=1)
    assert f"resuming: {len(finished)} of 6 points already in" in result.stdout, result.stdout
    rows = read_rows(out)
    check_rows(model, direct, rows)
    by_key = {r["key"]: r for r in rows}
    for r in finished:  # not run again: the same row, initialisation time and worker included
        assert by_key[r["key"]] == r


BAD_STUDIES = [
    # (study text, words the refusal must contain)
    ("[grid]\nFnn = 9.3e3\n", ["'Fnn'", "did you mean Fn"]),
    ("[grid]\nnWheels = [1, 0]\n", ["point 2", "nWheels = 0", "1 <= nWheels <= 64"]),
    ("[grid]\ntolerance = 2.0\n", ["tolerance = 2.0", "1e-12 <= tolerance <= 1"]),
    ("[grid]\nFn = -1.0\n", ["Fn = -1.0", "0 <= Fn <= 1e7"]),
    ("[grid]\nseed = 1.5\n", ["seed = 1.5", "Integer"]),
    ("[grid]\nlc = 1e-3\n", ["lc is an output"]),
    ("[grid]\nsolver = 'implicit'\n", ["solver = 'implicit'", "static (1), explicit (2)"]),
    ("[grid]\ndressing = 'X'\n", ["dressing = 'X'", "C, M, F"]),
    ("[grid]\nmu = 0.5\nFt = 1e3\n", ["both mu and Ft"]),
    ("[grid]\ndressing = 'C'\nf_d = 1e-4\n", ["also gives f_d"]),
    ("[[points]]\nFn = 1e3\n[[points]]\nFn = 1e3\n", ["point 2 repeats", "point 1"]),
    ("[grids]\nFn = 1e3\n", ["unknown section(s) grids"]),
]


@pytest.mark.parametrize("text,words", BAD_STUDIES, ids=[w[0] for _, w in BAD_STUDIES])
def test_a_bad_study_is_refused_naming_the_variable_and_what_is_allowed(text, words, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(sweep_study.StudyError) as refusal:
        sweep_study.load_study(path, FMU_PATH)
    for w in words:
        assert w in str(refusal.value), str(refusal.value)


def test_the_declared_ranges_come_from_the_fmu(model, tmp_path):
    """The refusal quotes the model description's own bounds (no copied list): a value just
    inside them is taken, one just outside refused."""
    nu = model.variables["nu_s"]
    upper = float(nu.max)
    path = tmp_path / "edge.csv"
    path.write_text(f"nu_s,Fn\n{upper},1e3\n")
    _, points = sweep_study.load_study(path, FMU_PATH)
    assert points[0]["values"] == {"nu_s": upper, "Fn": 1e3}
    path.write_text(f"nu_s,Fn\n{upper * 1.01},1e3\n")
    with pytest.raises(sweep_study.StudyError,
                       match=rf"edge.csv row 2: nu_s = {upper * 1.01!r} is out of the FMU's declared range"):
        sweep_study.load_study(path, FMU_PATH)


def test_the_command_refuses_a_bad_study_before_starting_a_cluster(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("wheel,nWheels,Fn\nA46I8V,1,9.3e3\nA46I8V,5000,9.3e3\n")
    out = tmp_path / "rows.csv"
    result = run_sweep(path, "--out", out, check_rc=2)
    assert "study refused: bad.csv row 3: nWheels = 5000" in result.stderr, result.stderr
    assert "1 <= nWheels <= 64" in result.stderr
    assert "LocalCluster" not in result.stdout and not out.exists()
