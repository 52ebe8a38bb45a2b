"""Workers as batch jobs (dask-jobqueue): the job script a campaign submits, from the command line's options."""
import sys

import pytest

from campaign_certs import certificates
from cosim import campaign as cc
from fmikit.campaign import Tls
from fmikit.campaign.batch import batch_cluster


def _script(kind, argv, tls=None):
    args = cc.parse_args(["scenario.toml", "--out", "o", "--jobqueue", kind, *argv])
    cluster = batch_cluster(args.jobqueue, tls=tls, **args.job_options)
    try:
        return cluster.job_script(), cluster.scheduler_address
    finally:
        cluster.close()


def test_slurm_job_script_runs_one_single_threaded_worker_per_core():
    script, address = _script("slurm", ["--job-option", "cores=8", "--job-option", "memory=16GB",
                                        "--job-option", "walltime=02:00:00", "--job-option", "queue=short",
                                        "--job-option", "account=arm", "--job-option", "directive=--exclusive",
                                        "--job-option", "prologue=source /opt/arm/venv/bin/activate"])
    lines = script.splitlines()
    for directive in ("#SBATCH -p short", "#SBATCH -A arm", "#SBATCH --cpus-per-task=8", "#SBATCH --mem=15G",
                      "#SBATCH -t 02:00:00", "#SBATCH --exclusive"):
        assert directive in lines, script
    worker = next(ln for ln in lines if "distributed.cli.dask_worker" in ln)
    assert worker.startswith(f"{sys.executable} -m distributed.cli.dask_worker {address} ")
    assert "--nthreads 1" in worker and "--nworkers 8" in worker and "--nanny" in worker
    assert lines.index("source /opt/arm/venv/bin/activate") < lines.index(worker)
    assert address.startswith("tcp://")


def test_pbs_job_script_over_tls(tmp_path):
    ca, cert, key = certificates(tmp_path)
    script, address = _script("pbs", ["--job-option", "cores=2", "--job-option", "queue=batch",
                                      "--job-option", "python=/opt/arm/venv/bin/python"], tls=Tls(ca, cert, key))
    lines = script.splitlines()
    assert "#PBS -q batch" in lines and any(ln.startswith("#PBS -l select=1:ncpus=2") or
                                            ln.startswith("#PBS -l nodes=1:ppn=2") for ln in lines), script
    worker = next(ln for ln in lines if "distributed.cli.dask_worker" in ln)
    assert worker.startswith(f"/opt/arm/venv/bin/python -m distributed.cli.dask_worker {address} ")
    assert address.startswith("tls://")
    for flag, path in (("--tls-ca-file", ca), ("--tls-cert", cert), ("--tls-key", key)):
        assert f"{flag} {path}" in worker, worker


@pytest.mark.parametrize("bad", ["cores=0", "colour=red", "cores"])
def test_a_bad_job_option_is_one_line(bad, capsys):
    with pytest.raises(SystemExit):
        cc.parse_args(["s.toml", "--out", "o", "--jobqueue", "slurm", "--job-option", bad])
    err = capsys.readouterr().err
    assert f"--job-option {bad!r}" in err


def test_the_local_cluster_and_its_dashboard_listen_on_loopback_only():
    """A Dask scheduler runs any code its clients send: the default cluster is reachable from this machine only."""
    import psutil
    from urllib.parse import urlparse

    from fmikit.campaign.runner import _Cluster
    c = _Cluster(workers=1)
    try:
        info = c.client.scheduler_info()
        addresses = [c.client.scheduler.address, *info["workers"]]
        assert all(urlparse(a).hostname == "127.0.0.1" for a in addresses), addresses
        dashboard = urlparse(c.cluster.dashboard_link)
        assert dashboard.hostname == "127.0.0.1", c.cluster.dashboard_link
        # every socket this process listens on (the scheduler and the dashboard run here) is on loopback
        ours = [s for s in psutil.Process().net_connections(kind="inet") if s.status == psutil.CONN_LISTEN]
        assert ours and all(s.laddr.ip == "127.0.0.1" for s in ours), ours
        assert dashboard.port in {s.laddr.port for s in ours}
    finally:
        c.close()
