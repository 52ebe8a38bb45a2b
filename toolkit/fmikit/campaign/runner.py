"""Run a campaign on Dask: plan the runs, batch them, collect results into part files, merge one table.

The output folder (parts, resume, the merge) is :mod:`fmikit.campaign.store`'s. A run that fails (FMU
error, divergence, metrics error) is a row with status "failed" and its message. A run past its
``timeout_s`` is a row with status "timeout" (the worker's child process holding it is killed and
replaced, :mod:`fmikit.campaign.worker`); a run whose process dies is a row with status "lost". A batch
whose worker is lost is recomputed by Dask on another worker; if Dask gives up on it (KilledWorker) its
runs are resubmitted one per task, so only a run that kills every worker it lands on is recorded "lost".
A resumed campaign retries "lost" runs, and "timeout" runs when asked (``retry_timeouts``).

Workers share nothing with the client but the scheduler: the FMUs, the modules of the scenario's folder
and the campaign's plan (the :class:`Planner`, pickled) go to every worker by content hash
(:mod:`fmikit.campaign.shipping`), and each worker checks before any run that it has them and can import
the metrics function. A task names its runs by index only; the worker makes each run from the plan and
returns the batch's part, which the client writes as it is. So the client holds, and the scheduler
passes on, a few hundred bytes per batch: neither the client nor a scheduler in its process (a
LocalCluster's) grows with the number of runs, nor do Dask's logs of recent messages.
"""
from __future__ import annotations

import logging
import math
import os
import pickle
import time
import uuid
from pathlib import Path

from . import shipping, worker
from .progress import Progress
from .schema import Scenario, default_timeout_s, resolve_system
from .store import LOST, PART_TRAJECTORY_ROWS, CampaignError, RunSet, Store, encode_part, run_cost

__all__ = ["Batcher", "CampaignError", "Planner", "RunOrder", "Store", "Tls", "batches", "manifest", "plan",
           "run_campaign"]


# ----------------------------------------------------------------------------------------------------------
# Plan
# ----------------------------------------------------------------------------------------------------------

class Planner:
    """The runs of a campaign, each made when asked for (a campaign of 10^5 runs is never all in memory).

    ``common``: what every run shares. A run names its FMUs by content hash ({instance: sha256}, also its
    ``fmu.INSTANCE`` columns); ``common["files"]`` gives each hash's file name and ``common["sources"]``
    its path on the client. Every system of the grid is resolved (and its FMUs hashed) here, once per
    combination of system options."""

    def __init__(self, sc: Scenario, systems):
        self.sc = sc
        modules = shipping.scenario_modules(sc.base_dir)
        self.common = {
            "stop_time": sc.stop_time, "start_time": sc.start_time, "ordering": sc.ordering,
            "record_every": sc.record_every, "metrics": sc.metrics, "metrics_options": sc.metrics_options,
            "trajectories": sc.trajectories, "files": {}, "sources": {},
            "modules": shipping.sha256(modules) if modules else None, "base_dir": str(sc.base_dir),
            "run_info": {"stop_time": sc.stop_time, "start_time": sc.start_time, "ordering": sc.ordering}}
        digests = {}                            # client path -> sha256, each file read once
        self._systems = {}                      # system options of a grid point -> (spec, {instance: sha256})
        for g in range(sc.grid_size):
            key = self._system_key(g)
            if key in self._systems:
                continue
            spec = resolve_system(sc, g, systems)
            hashed = {}
            for inst, path in spec.fmus.items():
                if path not in digests:
                    digests[path] = shipping.file_hash(path)
                    self.common["files"][digests[path]] = Path(path).name
                    self.common["sources"][digests[path]] = str(path)
                hashed[inst] = digests[path]
            self._systems[key] = spec, hashed
        self._draw = (None, None)

    def _system_key(self, g):
        return tuple(v for var, v in self.sc.grid_point(g) if var.kind == "system")

    def step(self, r):
        """The macro step of run ``r`` (its cost is the number of steps)."""
        g = self.sc.run_point(r)[0]
        for var, value in self.sc.grid_point(g):
            if var.kind == "step":
                return value
        return self.sc.step

    def __getstate__(self):
        # what a worker needs to make runs (the scenario, the resolved systems, common); no draw cache
        return {"sc": self.sc, "common": self.common, "_systems": self._systems}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._draw = (None, None)

    def run(self, r):
        """The picklable dict of run ``r``."""
        sc = self.sc
        g, sample, s = sc.run_point(r)
        spec, hashed = self._systems[self._system_key(g)]
        if self._draw[0] != s:                  # runs are sample-major: consecutive runs share their draw
            self._draw = (s, sc.draw(s))
        params = {inst: dict(v) for inst, v in sc.parameters.items()}
        step = sc.step
        columns = {f"fmu.{inst}": d for inst, d in hashed.items()}
        columns["step"] = step
        for var, value in sc.grid_point(g) + self._draw[1]:
            if var.kind == "step":
                step = value
                columns["step"] = value
            elif var.kind == "system":
                columns[var.key] = value
            else:
                if var.kind == "factor":
                    columns[f"factor.{var.key}"] = value
                elif var.apply != "value":
                    columns[f"draw.{var.key}"] = value
                for t, c in zip(var.targets, var.coefficients or (1.0,) * len(var.targets)):
                    inst, name = t.split(".", 1)
                    base = sc.parameters.get(inst, {}).get(name)
                    x = c * value                      # exact for c = 1
                    eff = x if var.apply == "value" else base * x if var.apply == "scale" else base + x
                    params.setdefault(inst, {})[name] = eff
                    columns[f"param.{t}"] = eff
        record = spec.record if sc.record is None else sc.record
        timeout = sc.timeout_s if sc.timeout_s is not None else default_timeout_s(step, sc.start_time, sc.stop_time)
        return {"run": r, "grid": g, "sample": sample, "fmus": hashed,
                "connections": tuple(spec.connections), "record": list(record) if record else None,
                "parameters": params, "step": step, "columns": columns, "timeout_s": timeout}


def plan(sc: Scenario, systems):
    """(common, runs): what every run shares, and every run's dict in run order (:class:`Planner`)."""
    p = Planner(sc, systems)
    return p.common, [p.run(r) for r in range(sc.n_runs)]


def manifest(common):
    """The files to ship to the workers (FMUs and the scenario folder's modules), by hash."""
    m = shipping.Manifest()
    for digest, path in common["sources"].items():
        if m.add_file(path) != digest:
            raise CampaignError(f"{path} changed while the campaign was planned; run it again")
    if common["modules"]:
        data = shipping.scenario_modules(common["base_dir"])
        if m.add_bytes(shipping.MODULES, data) != common["modules"]:
            raise CampaignError(f"the modules of {common['base_dir']} changed while the campaign was planned")
    return m


class RunOrder:
    """The pending runs of a campaign in the order they are handed out, made one at a time.

    Waves of a quarter of the samples (an interrupted campaign holds complete low samples: its runs can be
    kept as a smaller campaign, ``campaign.samples`` lower); within a wave the longest runs first (most
    macro steps, so the tail is short), then by run index. Only the finished runs' :class:`RunSet` and a
    few counters are held, never a list of runs: the order follows from the grid's mixed-radix indices."""

    def __init__(self, planner: Planner, done: RunSet | None = None):
        sc = planner.sc
        self.G, self.S = sc.grid_size, sc.samples
        self.done = done if done is not None else RunSet(sc.n_runs)
        self.left = sc.n_runs - len(self.done)
        last = self.done.last_missing()
        self.wave = max(1, math.ceil(((sc.run_point(last)[1] if last is not None else 0) + 1) / 4))
        axes = [k for k, v in enumerate(sc.grid) if v.kind == "step"]
        if axes:
            k = axes[0]
            values = sc.grid[k].values
            self.stride = math.prod(len(v.values) for v in sc.grid[k + 1:])
            self.block = self.stride * len(values)
            by_cost = {}
            for i, h in enumerate(values):
                by_cost.setdefault(1.0 / h, []).append(i)
            self.classes = [(tuple(by_cost[c]), values[by_cost[c][0]]) for c in sorted(by_cost, reverse=True)]
        else:
            self.stride = self.block = None
            self.classes = [(None, sc.step)]
        self._it = self._generate()
        self._next = next(self._it, None)

    def _grid_indices(self, digits):
        if digits is None:
            yield from range(self.G)
            return
        for base in range(0, self.G, self.block):
            for i in digits:
                yield from range(base + i * self.stride, base + (i + 1) * self.stride)

    def _generate(self):
        done, G = self.done, self.G
        for w0 in range(0, self.S, self.wave):
            for digits, step in self.classes:
                for s in range(w0, min(w0 + self.wave, self.S)):
                    for g in self._grid_indices(digits):
                        if s * G + g not in done:
                            yield s * G + g, s, step

    def peek(self):
        """The next (run, sample, step), or None."""
        return self._next

    def take(self, n):
        out = []
        while self._next is not None and len(out) < n:
            out.append(self._next)
            self._next = next(self._it, None)
        self.left -= len(out)
        return out


def batches(planner, n_workers, batch_size=None, factor=4, max_size=4096, done=None):
    """Every batch of a campaign at once (the order of :class:`RunOrder`, the sizes of :class:`Batcher`
    without measurements: 1/(factor * n_workers) of what is left, 1..max_size runs); each run as
    {"run", "sample", "step"}. The runner sizes its batches from measured run times instead."""
    b = Batcher(RunOrder(planner, done), n_workers, batch_size, factor=factor, max_size=max_size)
    out = []
    while b.left:
        out.append([{"run": r, "sample": s, "step": h} for r, s, h in b.next()])
    return out


class Batcher:
    """Hands out batches of the pending runs of a :class:`RunOrder`.

    Size of the next batch: ``batch_size`` if given; else the runs left / (factor * workers) (so the tail
    is short), at most ``max_size`` and at most what fits in ``target_s`` seconds at the run time measured
    so far (seconds per macro step, from finished runs), at least 1. Before any measurement: 1 run.
    """

    def __init__(self, order, n_workers, batch_size=None, factor=4, max_size=4096, target_s=None):
        self.order = order
        self.n_workers = max(1, n_workers)
        self.batch_size, self.factor, self.max_size, self.target_s = batch_size, factor, max_size, target_s
        self.seconds = self.cost = 0.0

    @property
    def left(self):
        return self.order.left

    def measured(self, seconds, cost):
        """Runs finished: their measured time [s] and their cost (:func:`fmikit.campaign.store.run_cost`)."""
        self.seconds += seconds
        self.cost += cost

    def next(self):
        """The next batch: [(run, sample, step)]."""
        if self.batch_size:
            size = self.batch_size
        else:
            size = min(self.max_size, math.ceil(self.left / (self.factor * self.n_workers)))
            if self.target_s is not None:
                if self.cost > 0:
                    per_run = self.seconds / self.cost * (1.0 / self.order.peek()[2])
                    size = min(size, int(self.target_s / per_run) if per_run > 0 else size)
                else:
                    size = 1
            size = max(1, size)
        return self.order.take(size)


# ----------------------------------------------------------------------------------------------------------
# Execution
# ----------------------------------------------------------------------------------------------------------

class Tls:
    """A CA certificate, and the certificate and key signed by it that the client, the scheduler and the
    workers present (PEM files). Every connection is then TLS, both ends checked against the CA."""

    def __init__(self, ca_file, cert, key=None):
        for what, path in (("CA certificate", ca_file), ("certificate", cert), ("key", key)):
            if path is not None and not Path(path).is_file():
                raise CampaignError(f"TLS {what} {path} does not exist")
        self.ca_file, self.cert, self.key = str(ca_file), str(cert), str(key) if key else None

    def security(self):
        from distributed.security import Security
        return Security(require_encryption=True, tls_ca_file=self.ca_file, tls_client_cert=self.cert,
                        tls_client_key=self.key, tls_scheduler_cert=self.cert, tls_scheduler_key=self.key,
                        tls_worker_cert=self.cert, tls_worker_key=self.key)

    def config(self):
        """Dask settings of the same files: what a scheduler and workers started by SSH inherit."""
        tls = {"ca-file": self.ca_file, "client": {"cert": self.cert, "key": self.key},
               "scheduler": {"cert": self.cert, "key": self.key}, "worker": {"cert": self.cert, "key": self.key}}
        return {"distributed.comm.require-encryption": True, "distributed.comm.tls": tls}


#: Dask settings of the workers a campaign starts itself (a local cluster, SSH hosts). The statistical
#: profiler is off: it samples the worker's threads 100 times a second for the dashboard's profile page and
#: keeps up to 1 000 one-second profiles, memory that grows with a campaign's duration for its first ~17 min.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


def local_cluster(n_workers):
    """A LocalCluster of ``n_workers`` single-threaded worker processes with WORKER_CONFIG, listening on the
    loopback interface only (a Dask scheduler runs any code its clients send)."""
    import dask
    from distributed import LocalCluster
    with dask.config.set(WORKER_CONFIG):         # the nannies pass the config of their making to the workers
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)


class _Cluster:
    """A Client on ``scheduler``, on a scheduler and workers started over SSH on ``ssh`` hosts (the first one
    also runs the scheduler; ``workers`` processes per host), or on a LocalCluster of ``workers`` processes
    (default: cores) listening on the loopback interface only."""

    def __init__(self, scheduler=None, workers=None, tls=None, ssh=None, ssh_options=None, remote_python=None,
                 jobqueue=None):
        from distributed import Client
        self.cluster = None
        security = tls.security() if tls else None
        if jobqueue:
            from .batch import batch_cluster
            kind, jobs, options = jobqueue
            self.cluster = batch_cluster(kind, tls=tls, **options)
            self.cluster.scale(jobs=jobs)
            self.client = Client(self.cluster, security=security)
            self.client.wait_for_workers(1)     # the other jobs' workers join when the queue starts them
        elif scheduler:
            if scheduler.startswith("tls://") and tls is None:
                raise CampaignError(f"cannot connect to the scheduler {scheduler}: it speaks TLS; give its CA "
                                    "certificate and a certificate it signed (--tls-ca-file, --tls-cert, --tls-key)")
            try:
                self.client = Client(scheduler, security=security, timeout=30)
            except (OSError, TimeoutError) as e:
                raise CampaignError(f"cannot connect to the scheduler {scheduler}: "
                                    f"{' '.join(f'{type(e).__name__}: {e}'.split())}") from None
            if workers:
                self.client.wait_for_workers(workers)
        elif ssh:
            import dask
            from distributed import SSHCluster
            per_host = workers or 1
            logging.getLogger("distributed.deploy.ssh").setLevel(logging.WARNING)   # not one line per process
            with dask.config.set({**WORKER_CONFIG, **(tls.config() if tls else {})}):
                self.cluster = SSHCluster(
                    [ssh[0], *ssh], connect_options=dict(ssh_options or {}),
                    worker_options={"nthreads": 1, "n_workers": per_host},
                    scheduler_options={"host": ssh[0], "port": 0, "dashboard": False,
                                       **({"protocol": "tls"} if tls else {})},
                    remote_python=remote_python, security=security)
            self.client = Client(self.cluster, security=security)
            self.client.wait_for_workers(per_host * len(ssh))
        else:
            n = workers or os.cpu_count() or 1
            self.cluster = local_cluster(n)
            self.client = Client(self.cluster)
            self.client.wait_for_workers(n)

    def close(self):
        from distributed import LocalCluster
        try:
            if isinstance(self.cluster, LocalCluster):
                # the workers first, while their scheduler still answers: a worker whose heartbeat meets a
                # closed scheduler logs a traceback at ERROR (dask/distributed#7192), after the campaign's
                # own one-line error or table
                try:
                    self.client.retire_workers(close_workers=True, remove=True)
                except Exception:  # noqa: BLE001 - best effort: closing the cluster below ends them anyway
                    pass
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


def _worker_count(client) -> int:
    """Workers the scheduler has now (at least 1: a campaign waits for a worker that joins later)."""
    return max(1, len(client.nthreads()))


def _ship(client, planner, sc):
    """Give every worker (also those joining later) the campaign's files and its plan; check each worker can
    run it. Returns the plan's digest, the name the tasks give it."""
    m = manifest(planner.common)
    digest = m.add_bytes(worker.PLAN, pickle.dumps(planner, protocol=pickle.HIGHEST_PROTOCOL))
    worker.register_plan(digest, planner)               # a batch run in this process finds it here
    from .plugin import ShippedFiles          # Dask's: imported where a campaign runs, not by the workers' children
    client.register_plugin(ShippedFiles(m.blobs, m.name), name=m.name)
    addresses = list(client.scheduler_info().get("workers", {}))
    futures = [client.submit(worker.preflight, planner.common, digest, workers=[a], allow_other_workers=False,
                             pure=False, key=f"campaign-preflight-{uuid.uuid4().hex[:8]}") for a in addresses]
    for a, f in zip(addresses, futures):
        problem = f.result()
        if problem:
            raise CampaignError(f"{sc.source}: worker {a}: {problem} (install the package that provides it on "
                                "every worker, or put the module in the scenario's folder)"
                                if "metrics.function" in problem else f"{sc.source}: worker {a}: {problem}")
    return digest


def _lost_part(planner, run, e):
    """The part of a run whose every worker was lost (Dask gave up on it)."""
    msg = " ".join(f"{type(e).__name__}: {e}".split())
    return encode_part([planner.run(run)], [{"run": run, "status": LOST, "message": f"worker lost: {msg}",
                                             "metrics": {}, "elapsed": float("nan"), "worker": ""}], run_cost)


def _run_batches(client, planner, digest, batcher, store, prog):
    """Submit the batches, a few in flight per worker, and write each finished one's part; returns the
    largest number of workers seen."""
    from distributed import as_completed
    n_workers = _worker_count(client)
    tag = planner.sc.fingerprint[:8]
    futures = {}

    def submit(runs):
        key = f"campaign-{tag}-{runs[0]}-{uuid.uuid4().hex[:8]}"
        fut = client.submit(worker.run_batch, digest, worker.pack_runs(runs), key=key, pure=False)
        futures[fut] = runs
        return fut

    try:
        # later batches are sized from the run times measured
        ac = as_completed([submit([r for r, _, _ in batcher.next()]) for _ in range(2 * n_workers) if batcher.left])
        for fut in ac:
            runs = futures.pop(fut)
            try:
                part = fut.result()
            except Exception as e:  # noqa: BLE001 - KilledWorker and friends: the worker was lost
                if len(runs) > 1:
                    for r in runs:
                        ac.add(submit([r]))
                    continue
                part = _lost_part(planner, runs[0], e)
            store.write_part(part)
            batcher.measured(part["seconds"], part["cost"])
            # a worker that joined (or left) since the start changes how many batches are kept in flight
            n_now = _worker_count(client)
            n_workers, batcher.n_workers = max(n_workers, n_now), n_now
            while batcher.left and len(futures) < 2 * n_now:
                ac.add(submit([r for r, _, _ in batcher.next()]))
            prog.update(ok=part["count"] - part["failed"], failed=part["failed"])
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        raise
    return n_workers


def _max_batch(sc, max_size=4096):
    """Runs per batch at most: a batch's part holds at most PART_TRAJECTORY_ROWS rows of trajectories."""
    if not sc.trajectories:
        return max_size
    rows = math.ceil((sc.stop_time - sc.start_time) / sc.trajectories["every"]) + 1
    return max(1, min(max_size, PART_TRAJECTORY_ROWS // rows))


#: the modules of the campaign extra that a campaign imports (lazily, so that the rest of fmikit needs none)
CAMPAIGN_MODULES = ("distributed", "pyarrow", "pandas")


def require_campaign_extra():
    """One clear line, before any work, when the campaign extra is not installed."""
    import importlib.util
    missing = [m for m in CAMPAIGN_MODULES if importlib.util.find_spec(m) is None]
    if missing:
        raise CampaignError(f"a campaign needs fmikit's campaign extra; not installed: {', '.join(missing)} "
                            "(pip install \"fmikit[campaign]\", or \"./toolkit[campaign]\" from a clone)")


def run_campaign(sc: Scenario, out_dir, systems, scheduler=None, workers=None, batch_size=None, restart=False,
                 progress=True, client=None, stream=None, target_batch_s=5.0, tls=None, ssh=None, ssh_options=None,
                 remote_python=None, retry_timeouts=False, jobqueue=None):
    """Run (or resume) the campaign; returns a summary dict (runs, skipped, ran, wall_s, workers, failed,
    timeout, missing: the first runs no part holds, n_missing, scheduler, path).

    ``client``: an existing distributed.Client to use (then ``scheduler``/``workers`` are ignored).
    ``tls``: a :class:`Tls` for ``scheduler`` or ``ssh``. ``ssh``: host names; ``ssh_options``: asyncssh's
    connect options (port, username, client_keys, known_hosts). ``jobqueue``: (kind, jobs, options of
    :func:`fmikit.campaign.batch.batch_cluster`). ``retry_timeouts``: run the runs that timed out before again.
    ``target_batch_s``: batches are sized to take about this long (from measured run times), so that the
    scheduling cost per batch (a few ms) is a small fraction and progress is reported often.
    """
    require_campaign_extra()
    planner = Planner(sc, systems)
    n_runs = sc.n_runs
    store = Store(out_dir, sc, n_runs, restart=restart, retry_timeouts=retry_timeouts)
    order = RunOrder(planner, store.finished())
    pending, skipped = order.left, n_runs - order.left
    prog = Progress(n_runs, already=skipped, stream=stream, enabled=progress)
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    t0 = time.perf_counter()
    n_workers = address = None
    if pending:
        owned = None
        if client is None:
            owned = _Cluster(scheduler, workers, tls=tls, ssh=ssh, ssh_options=ssh_options,
                             remote_python=remote_python, jobqueue=jobqueue)
            client = owned.client
        try:
            digest = _ship(client, planner, sc)
            address = client.scheduler.address
            batcher = Batcher(order, _worker_count(client), batch_size, target_s=target_batch_s,
                              max_size=_max_batch(sc))
            n_workers = _run_batches(client, planner, digest, batcher, store, prog)
        finally:
            if owned is not None:
                owned.close()
    wall = time.perf_counter() - t0
    prog.close()
    merged = store.merge(n_runs, list(planner.run(0)["columns"]))
    if pending:                                 # a call that only merged finished parts is no session of work
        store.log_session({"started": started, "wall_s": round(wall, 3), "ran": pending,
                           "skipped": skipped, "workers": n_workers, "runs": n_runs})
    return {"runs": n_runs, "skipped": skipped, "ran": pending, "wall_s": wall, "workers": n_workers,
            "failed": merged["failed"], "timeout": merged["timeout"], "missing": merged["missing"],
            "n_missing": merged["n_missing"], "scheduler": address, "path": str(Path(out_dir) / "runs.parquet")}
