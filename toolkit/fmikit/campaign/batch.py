"""Workers as jobs of a batch scheduler (SLURM, PBS) through dask-jobqueue.

The scheduler runs in the client's process; each job starts ``cores`` single-threaded worker processes
(one per core: the runs are CPU-bound and each holds its FMUs) that connect back to it. With a
:class:`~fmikit.campaign.runner.Tls`, the scheduler listens for TLS only and every job's workers present
the same certificate, which must then be readable at the same path on the compute nodes.
"""
from __future__ import annotations

import sys

KINDS = ("slurm", "pbs")


def batch_cluster(kind, cores=1, memory="2GB", walltime="01:00:00", queue=None, account=None, python=None,
                  tls=None, job_directives=(), prologue=(), interface=None):
    """A dask-jobqueue cluster of ``kind`` ("slurm" or "pbs") whose jobs each run ``cores`` worker processes.

    ``memory``: per job; ``walltime``: "HH:MM:SS"; ``queue`` (SLURM partition), ``account``: as the site
    names them; ``python``: the interpreter on the compute nodes (default: this one's path); ``prologue``:
    shell lines run before the workers (e.g. ``source /path/to/venv/bin/activate``); ``interface``: the
    network interface the nodes reach the client on (e.g. "ib0"). ``cluster.scale(jobs=N)`` submits N jobs.
    """
    if kind not in KINDS:
        raise ValueError(f"batch scheduler {kind!r}: expected one of {', '.join(KINDS)}")
    from dask_jobqueue import PBSCluster, SLURMCluster
    options = {"cores": cores, "processes": cores, "memory": memory, "walltime": walltime, "queue": queue,
               "account": account, "python": python or sys.executable, "job_extra_directives": list(job_directives),
               "job_script_prologue": list(prologue), "interface": interface,
               # a Dask scheduler runs any code its clients send: no dashboard
               "scheduler_options": {"dashboard_address": None}}
    if tls is not None:
        options.update(protocol="tls://", security=tls.security())
    return (SLURMCluster if kind == "slurm" else PBSCluster)(**options)
