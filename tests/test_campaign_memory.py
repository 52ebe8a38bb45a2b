"""The client's memory does not grow with the number of runs (issue 29).

A LocalCluster's scheduler runs in the client's process, and Dask keeps the last 1000 messages of every
stream whole when each is under 1 MB (``distributed.admin.low-level-log-length``): a task that carried
its batch's run dicts kept ~4 KB a run in the client. A task now names the campaign's plan by hash and
its runs by index; the workers make the runs. After a campaign of many small batches in this process,
no run dict is alive in it and every message Dask kept is small.
"""
import gc
import pickle
import textwrap

import pytest

from cosim import campaign as cc
from fmikit.campaign import load, run_campaign
from fmikit.campaign.runner import local_cluster

SCENARIO = """
[system]
name = "paper"
[simulation]
step = 1e-3
stop_time = 0.01
[parameters.plant]
m1 = 0.5
[metrics]
function = "cosim.campaign:campaign_metrics"
[campaign]
seed = 5
samples = 60
grid.system.controller = ["proposed", "sfsmc21"]
[campaign.draws.plant.m1]
distribution = "uniform"
low = 0.7
high = 1.3
apply = "scale"
"""


@pytest.fixture(scope="module")
def local(fmus):
    from distributed import Client
    with local_cluster(2) as cluster, Client(cluster) as client:
        client.wait_for_workers(2)
        yield cluster, client


def _run_dicts():
    gc.collect()
    return [o for o in gc.get_objects() if isinstance(o, dict) and "timeout_s" in o and "columns" in o]


def test_the_client_and_its_local_scheduler_keep_no_run(local, tmp_path):
    cluster, client = local
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent(SCENARIO))
    sc = load(path, cc.SYSTEMS)
    s = run_campaign(sc, tmp_path / "out", cc.SYSTEMS, client=client, progress=False, batch_size=3)
    assert s["ran"] == 120 and s["failed"] == 0 and s["n_missing"] == 0
    logs = [c.recent_message_log for c in cluster.scheduler.stream_comms.values()]
    logs.append(client.scheduler_comm.recent_message_log)
    sizes = [len(pickle.dumps(m)) for log in logs for m in log if m != "large-message"]
    assert len(sizes) >= 40, len(sizes)           # the 40 batches' tasks went through these streams
    assert max(sizes) < 16_000, max(sizes)        # a task names its runs; a batch of 3 run dicts is ~5 KB
    assert _run_dicts() == []


def _periodic_callbacks(dask_worker):
    return sorted(dask_worker.periodic_callbacks)


def test_the_workers_a_campaign_starts_keep_no_profile_history(local):
    """Dask's statistical profiler keeps up to 1000 one-second profiles per worker: a worker's memory that
    grows with the campaign's duration. The workers of fmikit's local cluster run without it."""
    cluster, client = local
    callbacks = client.run(_periodic_callbacks)
    assert len(callbacks) == 2 and all("heartbeat" in c for c in callbacks.values()), callbacks
    assert [w for w, c in callbacks.items() if "profile" in c or "profile-cycle" in c] == [], callbacks
    assert set(client.run(lambda dask_worker: len(dask_worker.profile_history)).values()) == {0}
