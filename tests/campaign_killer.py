"""Metrics function for tests/test_campaign_dask.py: kills its own process (the worker's child that runs
it) on run 3, like a segfaulting FMU; otherwise the study's metrics."""
import os
import signal

from cosim.campaign import campaign_metrics


def metrics(result, run):
    if run["run"] == 3:
        os.kill(os.getpid(), signal.SIGKILL)
    return campaign_metrics(result, run)
