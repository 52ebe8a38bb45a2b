"""Campaigns on a real Dask cluster: a scheduler and two worker processes on localhost (subprocesses),
the CLI through --scheduler, a worker killed mid-campaign, an interrupted and resumed campaign.

Short runs (0.2-0.6 s of simulated time) so that each test takes seconds.
"""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
DASK = Path(sys.executable).parent / "dask"
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


#: 2 controllers x 2 values of the plant's max_step (-1 is invalid: those runs fail) x 3 draws = 12 runs
FAILING = """
[system]
name = "paper"
[simulation]
step = 1e-3
stop_time = 0.2
[parameters.plant]
m1 = 0.5
q1_start = 0.2
[metrics]
function = "cosim.campaign:campaign_metrics"
[campaign]
seed = 3
samples = 3
grid.system.controller = ["proposed", "sfsmc21"]
grid.plant.max_step = [1e-4, -1.0]
[campaign.draws.plant.m1]
distribution = "uniform"
low = 0.7
high = 1.3
apply = "scale"
[campaign.draws.plant.q1_start]
distribution = "uniform"
low = -0.8
high = 0.8
apply = "offset"
[trajectories]
every = 0.05
variables = ["plant.q1", "controller.tau1"]
"""

#: 16 runs of 0.6 s at 1e-4 s (long enough to kill or interrupt one mid-campaign)
LONGER = FAILING.replace("stop_time = 0.2", "stop_time = 0.6").replace("step = 1e-3", "step = 1e-4") \
    .replace("grid.plant.max_step = [1e-4, -1.0]\n", "").replace("samples = 3", "samples = 8") \
    .split("[trajectories]")[0]


def _cli(scenario, out, *args, wait=True, timeout=300):
    cmd = [sys.executable, str(ROOT / "cosim" / "campaign.py"), str(scenario), "--out", str(out), *args]
    if not wait:
        return subprocess.Popen(cmd, env=ENV, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    r = subprocess.run(cmd, env=ENV, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr
    return r


def _parts(out):
    return sorted((Path(out) / "parts").glob("runs-*.parquet"))


def _part_runs(out):
    return [r for p in _parts(out) for r in pd.read_parquet(p)["run"]]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, fmus):
    """A `dask scheduler` and two `dask worker` processes (one single-threaded worker each)."""
    from distributed import Client
    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    procs = [subprocess.Popen([str(DASK), "scheduler", "--scheduler-file", str(sched_file), "--port", "0",
                               "--no-dashboard"], env=ENV, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        for _ in range(2):
            procs.append(subprocess.Popen([str(DASK), "worker", "--scheduler-file", str(sched_file), "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard", "--death-timeout", "60"],
                                          env=ENV, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(sched_file.read_text())["address"]
        client = Client(address, timeout=60)
        client.wait_for_workers(2, timeout=120)
        yield address, client
        client.close()
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    d = tmp_path_factory.mktemp("scenarios")
    (d / "failing.toml").write_text(textwrap.dedent(FAILING))
    (d / "longer.toml").write_text(textwrap.dedent(LONGER))
    return d


@pytest.fixture(scope="module")
def longer_reference(scenarios, tmp_path_factory):
    """The LONGER campaign with one local worker: the reference table."""
    out = tmp_path_factory.mktemp("ref") / "longer"
    _cli(scenarios / "longer.toml", out, "--workers", "1", "--no-progress")
    return out


def test_scheduler_two_workers_equals_one_local_worker(cluster, scenarios, tmp_path):
    address, client = cluster
    two, one = tmp_path / "two", tmp_path / "one"
    r = _cli(scenarios / "failing.toml", two, "--scheduler", address)
    assert "12 runs (0 finished before, 12 run now on 2 workers" in r.stdout
    assert "runs done" in r.stderr and "failed" in r.stderr            # progress on stderr
    _cli(scenarios / "failing.toml", one, "--workers", "1", "--no-progress")
    assert (two / "runs.parquet").read_bytes() == (one / "runs.parquet").read_bytes()
    assert (two / "trajectories.parquet").read_bytes() == (one / "trajectories.parquet").read_bytes()

    df = pd.read_parquet(two / "runs.parquet")
    assert list(df["run"]) == list(range(12))
    bad = df[df["param.plant.max_step"] < 0]
    assert len(bad) == 6 and set(bad["status"]) == {"failed"}
    # the FMU (or a master that checks min/max first) names the parameter and its value
    assert all("plant" in m and "max_step = -1.0" in m and "outside" in m for m in bad["message"])
    good = df[df["param.plant.max_step"] > 0]
    assert set(good["status"]) == {"ok"} and good["metric.iae1"].gt(0).all()
    # the draws are the same for every grid point of a sample (paired)
    assert df.groupby("sample")["param.plant.m1"].nunique().eq(1).all()
    # every run on one of the two workers (how the 12 runs split between them is Dask's choice, with the
    # machine's load: not asserted), and each worker's child process extracted each FMU once (the master's
    # cache, emptied here: no instance is alive after the campaign)
    timings = pd.read_parquet(two / "timings.parquet")
    who = {address: f"{os.uname().nodename}:{pid}" for address, pid in client.run(os.getpid).items()}
    assert len(timings) == 12 and set(timings["worker"]) <= set(who.values()), (timings, who)
    from fmikit.campaign.worker import release_extractions
    folders = client.run(release_extractions)
    # a worker that ran a good run extracted the plant, the reference and its one or two controllers, each
    # once; a worker given only refused runs (the parameter check comes first), or none, extracted nothing
    ran_ok = set(timings.merge(df[["run", "status"]], on="run").query("status == 'ok'")["worker"])
    for address, paths in folders.items():
        models = [Path(p).name.split("_")[1] for p in paths]
        assert len(models) == len(set(models)), paths
        assert (3 <= len(models) <= 4) if who[address] in ran_ok else models == [], (who[address], ran_ok, paths)
    assert ran_ok and ran_ok <= set(who.values())
    traj = pd.read_parquet(two / "trajectories.parquet")
    assert set(traj["run"]) == set(good["run"]) and (traj.groupby("run").size() == 5).all()


def test_worker_killed_mid_campaign(cluster, scenarios, tmp_path, longer_reference):
    address, client = cluster
    out = tmp_path / "killed"
    proc = _cli(scenarios / "longer.toml", out, "--scheduler", address, wait=False)
    killed = None
    deadline = time.time() + 120
    while killed is None and time.time() < deadline and proc.poll() is None:
        busy = [w for w, keys in client.processing().items() if any(str(k).startswith("campaign-") for k in keys)]
        if busy and _parts(out):
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed = pid
        time.sleep(0.05)
    stdout, stderr = proc.communicate(timeout=300)
    assert killed is not None, "no worker was busy while parts were being written"
    assert proc.returncode == 0, stderr
    runs = _part_runs(out)
    assert sorted(runs) == list(range(16))                # every run once: none lost, none duplicated
    df = pd.read_parquet(out / "runs.parquet")
    assert set(df["status"]) == {"ok"}
    assert (out / "runs.parquet").read_bytes() == (longer_reference / "runs.parquet").read_bytes()
    client.wait_for_workers(2, timeout=120)               # the nanny restarted the killed worker


def test_interrupt_and_resume(scenarios, tmp_path, longer_reference):
    out = tmp_path / "resumed"
    # Ctrl-C reaches the campaign as in a terminal: a shell without job control starts background jobs with
    # SIGINT ignored, which children inherit (and Python then installs no KeyboardInterrupt). Python's own
    # handler here makes the child's SIGINT the default again (exec resets a handled signal, not an ignored one)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = _cli(scenarios / "longer.toml", out, "--workers", "2", wait=False)
    finally:
        signal.signal(signal.SIGINT, previous)
    deadline = time.time() + 120
    while not _parts(out) and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "run the same command again to resume" in stderr
    first = _part_runs(out)
    assert 0 < len(first) < 16 and not (out / "runs.parquet").exists()
    r = _cli(scenarios / "longer.toml", out, "--workers", "2", "--no-progress")
    assert f"16 runs ({len(first)} finished before, {16 - len(first)} run now" in r.stdout
    assert sorted(_part_runs(out)) == list(range(16))
    assert (out / "runs.parquet").read_bytes() == (longer_reference / "runs.parquet").read_bytes()
    sessions = json.loads((out / "sessions.json").read_text())
    assert [s["ran"] for s in sessions] == [16 - len(first)]     # the interrupted session merged nothing


def test_other_campaign_in_the_same_folder_is_refused(scenarios, tmp_path, longer_reference):
    cmd = [sys.executable, str(ROOT / "cosim" / "campaign.py"), str(scenarios / "longer.toml"), "--out",
           str(longer_reference), "--set", "campaign.seed=4"]
    r = subprocess.run(cmd, env=ENV, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1
    assert "holds results of another campaign" in r.stderr and r.stderr.count("\n") == 1


def test_a_run_that_kills_its_process_is_recorded_lost_and_the_campaign_goes_on(scenarios, tmp_path):
    scenario = tmp_path / "killer.toml"
    scenario.write_text(textwrap.dedent(LONGER).replace("cosim.campaign:campaign_metrics", "campaign_killer:metrics")
                        .replace("stop_time = 0.6", "stop_time = 0.1").replace("samples = 8", "samples = 4"))
    env = {**ENV, "PYTHONPATH": ENV["PYTHONPATH"] + os.pathsep + str(ROOT / "tests")}
    r = subprocess.run([sys.executable, str(ROOT / "cosim" / "campaign.py"), str(scenario), "--out", str(tmp_path / "o"),
                        "--workers", "2", "--no-progress"], env=env, cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    df = pd.read_parquet(tmp_path / "o" / "runs.parquet")
    assert list(df["run"]) == list(range(8))
    lost = df[df["status"] == "lost"]
    assert list(lost["run"]) == [3]
    assert lost["message"].iloc[0] == "worker lost: the process running it died (SIGKILL)"
    assert set(df[df["run"] != 3]["status"]) == {"ok"}
    assert sorted(_part_runs(tmp_path / "o")) == list(range(8))
