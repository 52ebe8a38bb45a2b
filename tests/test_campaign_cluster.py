"""Campaigns on a cluster that shares nothing with the client but the scheduler.

* no shared files: a scheduler and two workers that cannot read the client's folder (a mount namespace
  hides it), a campaign of FMUs by path and a metrics module of the scenario's folder: every run ok, and
  runs.parquet byte-identical to a local one-worker run;
* a hung FMU: the run is "timeout", every other run ok, exit 0 within the limits, no process left behind;
  resuming does not repeat it unless asked;
* TLS: a client with the certificate runs a campaign; the scheduler ends the connection of a client that
  presents no certificate or one another CA signed;
* SSH: a scheduler and workers started over SSH on two loopback "hosts" (an sshd started here).
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import pandas as pd
import pytest

from campaign_certs import certificates as _certificates
from campaign_hang import HANG_RATE, decay

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}

METRICS = '''
import numpy as np


def final(result, run):
    """Final value and mean of every recorded variable (numbers the table can compare bit for bit)."""
    out = {}
    for name in result.names:
        v = np.asarray(result[name])
        out[name + ".end"] = float(v[-1])
        out[name + ".mean"] = float(v.mean())
    return out
'''

#: the paper's loop by path: 2 controllers x 3 draws of m1 = 6 runs of 0.2 s
BY_PATH = """
[system]
fmus.plant = "RobotArmPlant.fmu"
fmus.reference = "ReferenceTrajectory.fmu"
fmus.controller = "{controller}.fmu"
connections = {connections}
[simulation]
step = 1e-3
stop_time = 0.2
record = ["plant.q1", "plant.q2", "controller.tau1"]
[parameters.plant]
m1 = 0.5
[metrics]
function = "by_path_metrics:final"
[campaign]
seed = 5
samples = 3
grid.plant.m2 = [1.5, 1.8]
[campaign.draws.plant.m1]
distribution = "uniform"
low = 0.7
high = 1.3
apply = "scale"
"""

HANG = """
[system]
fmus.lag = "HangingDecay.fmu"
[simulation]
step = 1e-3
stop_time = 0.1
timeout_s = {timeout}
[metrics]
function = "hang_metrics:final"
[campaign]
grid.lag.rate = [1.0, 2.0, {hang}, 4.0]
"""


def _cli(scenario, out, *args, env=ENV, timeout=600, check=True):
    cmd = [sys.executable, str(ROOT / "cosim" / "campaign.py"), str(scenario), "--out", str(out), "--no-progress",
           *args]
    r = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    if check:
        assert r.returncode == 0, r.stderr
    return r


def _free_port(host="127.0.0.1"):
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def _wait_for(path, timeout=120):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if path.exists() and path.stat().st_size:
            return
        time.sleep(0.1)
    raise TimeoutError(f"{path} did not appear")


class Procs:
    """Processes started by a test, stopped (and reaped) at the end, the last started first."""

    def __init__(self):
        self.procs = []

    def start(self, cmd, **kw):
        p = subprocess.Popen(cmd, env=kw.pop("env", ENV), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True, **kw)
        self.procs.append(p)
        return p

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in reversed(self.procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture
def procs():
    ps = Procs()
    yield ps
    ps.stop()


def _scheduler(procs, d, *args):
    sched_file = d / "scheduler.json"
    procs.start([str(BIN / "dask"), "scheduler", "--scheduler-file", str(sched_file), "--host", "127.0.0.1",
                 "--port", "0", "--no-dashboard", *args], cwd=d)
    _wait_for(sched_file)
    return sched_file, json.loads(sched_file.read_text())["address"]


def _by_path_scenario(folder, fmus):
    from cosim import study
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("RobotArmPlant", "ReferenceTrajectory", "SFSMC21"):
        shutil.copy(fmus[name], folder / f"{name}.fmu")
    (folder / "by_path_metrics.py").write_text(METRICS)
    conns = "[" + ", ".join(f'["{a}", "{b}"]' for a, b in study.CONNECTIONS) + "]"
    scenario = folder / "by_path.toml"
    scenario.write_text(textwrap.dedent(BY_PATH.format(controller="SFSMC21", connections=conns)))
    return scenario


def _hidden_worker(procs, d, sched_file, client_dir, scenario, i):
    """A worker whose mount namespace hides ``client_dir`` (a tmpfs over it), its files in ``d/w<i>``."""
    worker = (f"exec {BIN / 'dask'} worker --scheduler-file {sched_file} --nthreads 1 --nworkers 1 "
              f"--no-dashboard --host 127.0.0.1 --local-directory {d / f'w{i}'}")
    # the probe file proves the folder is hidden from the worker before it starts
    return procs.start(["unshare", "-m", "sh", "-c", f"mount -t tmpfs none {client_dir} && "
                        f"test ! -e {scenario} && touch {d / f'hidden{i}'} && {worker}"], cwd=d)


def _worker_names(client):
    """The names timings.parquet gives the cluster's workers (host:pid of each worker process)."""
    return [f"{os.uname().nodename}:{pid}" for pid in client.run(os.getpid).values()]


def _shipped(d, i):
    return sorted(p.name for p in (d / f"w{i}").rglob("fmikit-files/*/*") if p.is_file())


def test_workers_that_cannot_read_the_client_s_folder(fmus, tmp_path, procs):
    """The scenario's folder (FMUs, metrics module) is hidden from both workers by a tmpfs mounted over it."""
    client_dir = tmp_path / "client"
    scenario = _by_path_scenario(client_dir, fmus)
    d = tmp_path / "cluster"
    d.mkdir()
    sched_file, address = _scheduler(procs, d)
    for i in range(2):
        _hidden_worker(procs, d, sched_file, client_dir, scenario, i)
    from distributed import Client
    with Client(address, timeout=60) as client:
        client.wait_for_workers(2, timeout=120)
        assert all((d / f"hidden{i}").exists() for i in range(2))
        # the workers really cannot read the FMU the client names
        seen = client.run(os.path.exists, str(client_dir / "RobotArmPlant.fmu"))
        assert set(seen.values()) == {False}
        remote, local = tmp_path / "remote", tmp_path / "local"
        r = _cli(scenario, remote, "--scheduler", address)
        assert "6 runs (0 finished before, 6 run now on 2 workers" in r.stdout
        _cli(scenario, local, "--workers", "1")
        df = pd.read_parquet(remote / "runs.parquet")
        assert set(df["status"]) == {"ok"}, df["message"].tolist()
        assert (remote / "runs.parquet").read_bytes() == (local / "runs.parquet").read_bytes()
        timings = pd.read_parquet(remote / "timings.parquet")
        # which worker took which run is Dask's choice: each took any, both had the files (below)
        assert len(timings) == 6 and set(timings["worker"]) <= set(_worker_names(client)), timings
        # the table records each FMU's hash, the hash of the client's file
        from fmikit.campaign.shipping import file_hash
        for inst, name in (("plant", "RobotArmPlant"), ("controller", "SFSMC21")):
            assert set(df[f"fmu.{inst}"]) == {file_hash(client_dir / f"{name}.fmu")}
        # each worker wrote each shipped file once into its own folder, and ran from there
        for i in range(2):
            assert _shipped(d, i) == SHIPPED


#: the FMUs, the scenario folder's modules and the campaign's plan (the pickled Planner the tasks name by hash)
SHIPPED = sorted(["RobotArmPlant.fmu", "ReferenceTrajectory.fmu", "SFSMC21.fmu", "modules.zip", "plan.pkl"])


def test_a_worker_that_joins_during_the_campaign_gets_the_files_and_runs(fmus, tmp_path, procs):
    """One hidden worker starts the campaign; once the first batch is written it is stopped and a second
    joins, gets the shipped files from the registered plugin and runs the rest (the campaign waits for a
    worker, and reruns the batch the first one held); the table is the one-worker table."""
    client_dir = tmp_path / "client"
    scenario = _by_path_scenario(client_dir, fmus)
    # 2 x 30 runs of 1 s: long enough (tens of seconds) for runs to be left when the first batch is written
    scenario.write_text(scenario.read_text().replace("stop_time = 0.2", "stop_time = 1.0")
                        .replace("samples = 3", "samples = 30"))
    d = tmp_path / "cluster"
    d.mkdir()
    sched_file, address = _scheduler(procs, d)
    first = _hidden_worker(procs, d, sched_file, client_dir, scenario, 0)
    from distributed import Client
    with Client(address, timeout=60) as client:
        client.wait_for_workers(1, timeout=120)
        (w0,) = _worker_names(client)
        remote, local = tmp_path / "remote", tmp_path / "local"
        cmd = [sys.executable, str(ROOT / "cosim" / "campaign.py"), str(scenario), "--out", str(remote),
               "--no-progress", "--scheduler", address, "--batch-size", "1"]
        campaign = subprocess.Popen(cmd, env=ENV, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    text=True)
        try:
            deadline = time.time() + 300
            while not list((remote / "parts").glob("runs-*.parquet")):
                assert campaign.poll() is None, campaign.communicate()
                assert time.time() < deadline, "no batch finished"
                time.sleep(0.1)
            os.killpg(first.pid, signal.SIGKILL)            # the first worker leaves: the rest is the second's
            first.wait()
            written = len(list((remote / "parts").glob("runs-*.parquet")))
            assert campaign.poll() is None and written < 60, written
            assert _shipped(d, 1) == []
            _hidden_worker(procs, d, sched_file, client_dir, scenario, 1)
            out, err = campaign.communicate(timeout=600)
        finally:
            if campaign.poll() is None:
                campaign.kill()
                campaign.wait()
        assert campaign.returncode == 0, err
        assert (d / "hidden1").exists()
    timings = pd.read_parquet(remote / "timings.parquet")
    per_worker = timings["worker"].value_counts()
    assert len(timings) == 60 and per_worker.get(w0, 0) >= 1 and set(per_worker.index) - {w0}, per_worker
    assert _shipped(d, 1) == SHIPPED
    _cli(scenario, local, "--workers", "1")
    df = pd.read_parquet(remote / "runs.parquet")
    assert set(df["status"]) == {"ok"}, df["message"].tolist()
    assert (remote / "runs.parquet").read_bytes() == (local / "runs.parquet").read_bytes()


def test_a_metrics_module_the_workers_lack_is_one_line_before_any_run(fmus, tmp_path, procs):
    scenario = _by_path_scenario(tmp_path / "client", fmus)
    text = scenario.read_text().replace("by_path_metrics:final", "no_such_metrics_module:final")
    scenario.write_text(text)
    r = _cli(scenario, tmp_path / "out", "--workers", "1", check=False)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1, r.stderr
    assert "metrics.function 'no_such_metrics_module:final' cannot be imported" in r.stderr
    assert "ModuleNotFoundError" in r.stderr and "install the package" in r.stderr
    assert not list((tmp_path / "out" / "parts").glob("*.parquet"))


@pytest.fixture(scope="module")
def hanging_fmu(tmp_path_factory):
    from fmikit.builder import build_fmu
    return Path(build_fmu("campaign_hang:SPEC", tmp_path_factory.mktemp("hang")))


def _processes_with(tag):
    """Processes whose environment holds ``tag`` (ours: the CLI, its workers and their children)."""
    found = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if tag.encode() in (p / "environ").read_bytes():
                    found.append(int(p.name))
            except OSError:
                pass
    return found


def _hang_scenario(hanging_fmu, tmp_path, timeout, metrics=METRICS, function="final", more_rates=()):
    """A scenario folder: the hanging FMU, the metrics module ``metrics`` and the HANG scenario with the
    time limit ``timeout``, metrics function ``hang_metrics:<function>`` and ``more_rates`` after its four."""
    folder = tmp_path / "scenario"
    folder.mkdir()
    shutil.copy(hanging_fmu, folder / "HangingDecay.fmu")
    (folder / "hang_metrics.py").write_text(metrics)
    text = HANG.format(timeout=timeout, hang=HANG_RATE).replace("hang_metrics:final", f"hang_metrics:{function}")
    text = text.replace(f"{HANG_RATE}, 4.0]", ", ".join(map(str, (HANG_RATE, 4.0, *more_rates))) + "]")
    scenario = folder / "hang.toml"
    scenario.write_text(textwrap.dedent(text))
    return scenario


def test_a_hung_fmu_is_a_timeout_row_and_the_campaign_goes_on(hanging_fmu, tmp_path):
    timeout = 8.0
    scenario = _hang_scenario(hanging_fmu, tmp_path, timeout)
    tag = f"FMIKIT_TEST_TAG={uuid.uuid4().hex}"
    env = {**ENV, tag.split("=")[0]: tag.split("=")[1]}
    out = tmp_path / "out"
    t0 = time.perf_counter()
    r = _cli(scenario, out, "--workers", "2", env=env, timeout=300)
    wall = time.perf_counter() - t0
    assert "4 runs (0 finished before, 4 run now on 2 workers" in r.stdout and "(1 timed out)" in r.stdout
    df = pd.read_parquet(out / "runs.parquet")
    assert list(df["status"]) == ["ok", "ok", "timeout", "ok"]
    hung = df.iloc[2]
    assert hung["message"].startswith(f"timeout: no result within {timeout:g} s") and pd.isna(hung["metric.lag.x.end"])
    for _, row in df[df["status"] == "ok"].iterrows():       # the other runs are right, not just "ok"
        assert row["metric.lag.x.end"] == decay(row["param.lag.rate"], 1e-3, 100)
    assert wall < 120, wall
    time.sleep(1.5)                  # a child's watchdog notices its parent's end within 0.5 s
    assert _processes_with(tag) == []

    # resumed: the timed-out run is not repeated; asked to, it is (and times out again)
    r = _cli(scenario, out, "--workers", "1", env=env)
    assert "4 runs (4 finished before, 0 run now" in r.stdout
    r = _cli(scenario, out, "--workers", "1", "--retry-timeouts", "--timeout", "3", env=env)
    assert "4 runs (3 finished before, 1 run now" in r.stdout
    df2 = pd.read_parquet(out / "runs.parquet")
    assert list(df2["status"]) == ["ok", "ok", "timeout", "ok"]
    assert df2.iloc[2]["message"].startswith("timeout: no result within 3 s")
    time.sleep(1.5)
    assert _processes_with(tag) == []


#: the METRICS module, and a run whose metrics kill their own process (the child), like a segfaulting FMU
KILLING_METRICS = METRICS + '''

def final_or_die(result, run):
    if run["columns"]["param.lag.rate"] == 5.0:
        import os, signal
        os.kill(os.getpid(), signal.SIGKILL)
    return final(result, run)
'''


@pytest.mark.parametrize("per_message", [2, 32])
def test_a_batch_goes_on_in_a_new_child_after_a_timeout_and_after_its_child_died(hanging_fmu, tmp_path,
                                                                                 monkeypatch, per_message):
    """worker.run_runs hands its child ``per_message`` runs at a time (2: the hung run opens a message, and
    after it the killing run closes one; 32: the whole batch in one message): the runs after one that timed
    out (its child killed) and after one whose child died run in a new child, each within its own limit."""
    from cosim import campaign as cc
    from fmikit.campaign import load, plan, worker
    monkeypatch.setattr(worker, "RUNS_PER_MESSAGE", per_message)
    timeout = 2.0
    scenario = _hang_scenario(hanging_fmu, tmp_path, timeout, KILLING_METRICS, "final_or_die", (5.0, 6.0))
    common, runs = plan(load(scenario, cc.SYSTEMS), cc.SYSTEMS)
    rates = [r["columns"]["param.lag.rate"] for r in runs]
    assert rates == [1.0, 2.0, HANG_RATE, 4.0, 5.0, 6.0]
    children = len(worker._ALL)
    t0 = time.perf_counter()
    results = worker.run_runs(common, runs)
    wall = time.perf_counter() - t0
    assert [r["run"] for r in results] == [r["run"] for r in runs]
    assert [r["status"] for r in results] == ["ok", "ok", "timeout", "ok", "lost", "ok"], results
    assert results[2]["message"].startswith(f"timeout: no result within {timeout:g} s")
    assert results[4]["message"] == "worker lost: the process running it died (SIGKILL)"
    assert timeout <= results[2]["elapsed"] < timeout + 2, results[2]["elapsed"]
    for res, rate in zip(results, rates):
        if res["status"] == "ok":
            assert res["metrics"]["lag.x.end"] == decay(rate, 1e-3, 100)
    assert wall < timeout + 60, wall
    assert len(worker._ALL) - children <= 1      # one more _Child at most: it restarts its process


# ----------------------------------------------------------------------------------------------------------
# TLS
# ----------------------------------------------------------------------------------------------------------

def _raw_tls_client(address, ca, cert=None, key=None, timeout=20):
    """A TLS client that trusts ``ca`` (and presents ``cert``/``key`` when given) connects to ``address``
    and reads: "data" when the server, having accepted it, speaks (a Dask scheduler sends its handshake
    first), else how the server ended the connection (the TLS alert's reason, "closed", "reset")."""
    import ssl
    host, port = address[len("tls://"):].rsplit(":", 1)
    ctx = ssl.create_default_context(ssl.Purpose.SERVER_AUTH, cafile=str(ca))
    if cert:
        ctx.load_cert_chain(str(cert), str(key))
    with socket.create_connection((host, int(port)), timeout=timeout) as raw:
        try:
            with ctx.wrap_socket(raw, server_hostname=host) as tls:      # the client checks the server here
                return "data" if tls.recv(1) else "closed"
        except ssl.SSLError as e:
            return e.reason
        except ConnectionResetError:
            return "reset"


def test_tls_scheduler_runs_a_campaign_for_a_client_with_the_certificate_and_refuses_others(fmus, tmp_path, procs):
    ca, cert, key = _certificates(tmp_path)
    tls = ["--tls-ca-file", str(ca), "--tls-cert", str(cert), "--tls-key", str(key)]
    d = tmp_path / "cluster"
    d.mkdir()
    sched_file, address = _scheduler(procs, d, "--protocol", "tls", *tls)
    assert address.startswith("tls://")
    procs.start([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                 "--host", "127.0.0.1", *tls], cwd=d)
    scenario = _by_path_scenario(tmp_path / "client", fmus)
    r = _cli(scenario, tmp_path / "tls", "--scheduler", address, "--workers", "1", *tls)
    df = pd.read_parquet(tmp_path / "tls" / "runs.parquet")
    assert len(df) == 6 and set(df["status"]) == {"ok"}
    # the scheduler itself refuses a client that trusts the right CA but presents no certificate, or one
    # another CA signed: it ends the connection with a TLS alert after the handshake, where it speaks to a
    # client with the campaign's certificate
    other = tmp_path / "other"
    other.mkdir()
    o_ca, o_cert, o_key = _certificates(other)
    assert _raw_tls_client(address, ca, cert, key) == "data"
    assert _raw_tls_client(address, ca) == "TLSV13_ALERT_CERTIFICATE_REQUIRED"
    # (the other CA bears the same name: the scheduler finds it by name, and its signature check fails)
    assert _raw_tls_client(address, ca, o_cert, o_key) == "TLSV1_ALERT_DECRYPT_ERROR"
    # the CLI without the certificate: one line, nothing run (the CLI stops before connecting)
    r = _cli(scenario, tmp_path / "plain", "--scheduler", address, check=False, timeout=120)
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert f"cannot connect to the scheduler {address}" in r.stderr
    # a client speaking plain TCP to the TLS port, and one trusting another CA (it refuses the scheduler)
    from distributed import Client
    with pytest.raises((OSError, TimeoutError)):
        Client(address.replace("tls://", "tcp://"), timeout=5)
    from distributed.security import Security
    with pytest.raises((OSError, TimeoutError)):
        Client(address, timeout=5, security=Security(tls_ca_file=str(o_ca), tls_client_cert=str(o_cert),
                                                     tls_client_key=str(o_key), require_encryption=True))


# ----------------------------------------------------------------------------------------------------------
# SSH
# ----------------------------------------------------------------------------------------------------------

@pytest.fixture
def sshd(tmp_path, procs):
    """An sshd on 127.0.0.2 and 127.0.0.3 (loopback only) with a throwaway host key, accepting one user key."""
    sshd_bin = shutil.which("sshd") or "/usr/sbin/sshd"
    if not Path(sshd_bin).exists():
        pytest.fail("sshd is not installed (apt-get install openssh-server): .ci/run installs it")
    d = tmp_path / "ssh"
    d.mkdir()
    for name in ("host_key", "user_key"):
        subprocess.run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", str(d / name)], check=True)
    shutil.copy(d / "user_key.pub", d / "authorized_keys")
    port = _free_port("127.0.0.2")
    user = os.environ.get("USER") or __import__("pwd").getpwuid(os.getuid()).pw_name
    (d / "sshd_config").write_text(textwrap.dedent(f"""\
        Port {port}
        ListenAddress 127.0.0.2
        ListenAddress 127.0.0.3
        HostKey {d / 'host_key'}
        AuthorizedKeysFile {d / 'authorized_keys'}
        PasswordAuthentication no
        KbdInteractiveAuthentication no
        PubkeyAuthentication yes
        PermitRootLogin prohibit-password
        StrictModes no
        UsePAM no
        PidFile {d / 'sshd.pid'}
        """))
    Path("/run/sshd").mkdir(exist_ok=True)          # sshd's privilege separation folder
    procs.start([sshd_bin, "-D", "-e", "-f", str(d / "sshd_config")])
    host_pub = (d / "host_key.pub").read_text().split()[:2]
    (d / "known_hosts").write_text("".join(f"[{h}]:{port} {' '.join(host_pub)}\n" for h in ("127.0.0.2", "127.0.0.3")))
    deadline = time.time() + 30
    for host in ("127.0.0.2", "127.0.0.3"):
        while True:
            try:
                socket.create_connection((host, port), timeout=1).close()
                break
            except OSError:
                if time.time() > deadline:
                    raise
                time.sleep(0.1)
    return {"port": port, "user": user, "key": d / "user_key", "known_hosts": d / "known_hosts"}


def test_ssh_deployment_on_two_loopback_hosts_over_tls(fmus, tmp_path, sshd):
    """Scheduler and one worker on 127.0.0.2, one worker on 127.0.0.3, every connection TLS."""
    scenario = _by_path_scenario(tmp_path / "client", fmus)
    ca, cert, key = _certificates(tmp_path)
    args = ["--ssh", "127.0.0.2,127.0.0.3", "--ssh-port", str(sshd["port"]), "--ssh-user", sshd["user"],
            "--ssh-key", str(sshd["key"]), "--ssh-known-hosts", str(sshd["known_hosts"]), "--workers", "1",
            "--remote-python", sys.executable, "--tls-ca-file", str(ca), "--tls-cert", str(cert), "--tls-key", str(key)]
    r = _cli(scenario, tmp_path / "ssh", *args, timeout=600)
    assert "6 runs (0 finished before, 6 run now on 2 workers at tls://127.0.0.2:" in r.stdout
    timings = pd.read_parquet(tmp_path / "ssh" / "timings.parquet")
    # every run on a worker process (which of the two took which run is Dask's choice)
    assert len(timings) == 6 and timings["worker"].str.fullmatch(rf"{os.uname().nodename}:\d+").all(), timings
    df = pd.read_parquet(tmp_path / "ssh" / "runs.parquet")
    assert set(df["status"]) == {"ok"}, df["message"].tolist()
    _cli(scenario, tmp_path / "local", "--workers", "1")
    assert (tmp_path / "ssh" / "runs.parquet").read_bytes() == (tmp_path / "local" / "runs.parquet").read_bytes()
