"""Run a campaign on Dask: plan the runs, batch them, collect results into part files, merge one table.

Output folder ``DIR``:

* ``campaign.json``     the scenario's fingerprint and size (a resumed campaign must be the same one)
* ``parts/runs-*.parquet``  one file per finished batch, written by the client and renamed into place
  (atomic): a part is there completely or not at all. A resumed campaign skips the runs they hold.
* ``runs.parquet``      the merged table, one row per run, sorted by run index; no timings, so the same
  scenario and seed give the same file bit for bit whatever the number of workers.
* ``timings.parquet``   run, elapsed_s (wall time inside the worker), cpu_s (its process CPU time), worker
* ``sessions.json``     one entry per invocation: start, wall time, runs run and skipped, workers
* ``trajectories.parquet``  (when the scenario asks for them) run, time and the decimated variables

A run that fails (FMU error, divergence, metrics error) is a row with status "failed" and its message. A
run past its ``timeout_s`` is a row with status "timeout" (the worker's child process holding it is
killed and replaced, :mod:`fmikit.campaign.worker`); a run whose process dies is a row with status
"lost". A batch whose worker is lost is recomputed by Dask on another worker; if Dask gives up on it
(KilledWorker) its runs are resubmitted one per task, so only a run that kills every worker it lands on
is recorded "lost". A resumed campaign retries "lost" runs, and "timeout" runs when asked
(``retry_timeouts``).

Workers share nothing with the client but the scheduler: the FMUs and the modules of the scenario's folder
go to every worker by content hash (:mod:`fmikit.campaign.shipping`), and each worker checks before any
run that it has them and can import the metrics function.
"""
from __future__ import annotations

import json
import logging
import math
import os
import time
import uuid
from pathlib import Path

from . import shipping, worker
from .progress import Progress
from .schema import Scenario, default_timeout_s, resolve_system
from .worker import LOST, TIMEOUT

META_COLUMNS = ("run", "grid", "sample", "status", "message")
TIMING_COLUMNS = ("elapsed_s", "cpu_s", "worker")


class CampaignError(RuntimeError):
    """The campaign cannot run (e.g. the output folder holds another campaign)."""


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

    def brief(self, r):
        """What batching needs of run ``r``: {"run", "sample", "step"}."""
        return {"run": r, "sample": self.sc.run_point(r)[1], "step": self.step(r)}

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


def batches(pending, n_workers, batch_size=None, factor=4, max_size=256):
    """Guided batching of all runs at once: the longest runs first, batches shrinking towards the end.

    Without ``batch_size``: each batch takes 1/(factor * n_workers) of what is left (1..max_size runs).
    The runner uses :class:`Batcher` (the same rule, bounded by measured run times); this is its static form.
    """
    b = Batcher(pending, n_workers, batch_size, factor=factor, max_size=max_size)
    out = []
    while b.left:
        out.append(b.next())
    return out


def _cost(run):
    """Relative cost of a run: its number of macro steps."""
    return 1.0 / run["step"]


class Batcher:
    """Hands out batches of pending runs in waves of samples, longest first within a wave.

    Waves (a quarter of the samples each) make an interrupted campaign hold complete low samples (its
    runs can be kept as a smaller campaign: ``campaign.samples`` lower); longest first keeps the tail short.

    Size of the next batch: ``batch_size`` if given; else the runs left / (factor * workers) (so the tail
    is short), at most ``max_size`` and at most what fits in ``target_s`` seconds at the run time measured
    so far (seconds per macro step, from finished runs), at least 1. Before any measurement: 1 run.
    """

    def __init__(self, pending, n_workers, batch_size=None, factor=4, max_size=256, target_s=None):
        wave = max(1, math.ceil((max((r["sample"] for r in pending), default=0) + 1) / 4))
        self.order = sorted(pending, key=lambda r: (r["sample"] // wave, -_cost(r)))
        self.i = 0
        self.n_workers = max(1, n_workers)
        self.batch_size, self.factor, self.max_size, self.target_s = batch_size, factor, max_size, target_s
        self.seconds = self.cost = 0.0

    @property
    def left(self):
        return len(self.order) - self.i

    def measured(self, runs, results):
        for run, res in zip(runs, results):
            e = res.get("elapsed")
            if e is not None and e == e:
                self.seconds += e
                self.cost += _cost(run)

    def next(self):
        if self.batch_size:
            size = self.batch_size
        else:
            size = min(self.max_size, math.ceil(self.left / (self.factor * self.n_workers)))
            if self.target_s is not None:
                if self.cost > 0:
                    per_run = self.seconds / self.cost * _cost(self.order[self.i])
                    size = min(size, int(self.target_s / per_run) if per_run > 0 else size)
                else:
                    size = 1
            size = max(1, size)
        out = self.order[self.i:self.i + size]
        self.i += len(out)
        return out


# ----------------------------------------------------------------------------------------------------------
# Store
# ----------------------------------------------------------------------------------------------------------

class Store:
    def __init__(self, out_dir, sc: Scenario, n_runs, restart=False, retry_timeouts=False):
        self.dir = Path(out_dir)
        self.parts = self.dir / "parts"
        self.n_runs = n_runs
        self.retry = (LOST, TIMEOUT) if retry_timeouts else (LOST,)
        self.parts.mkdir(parents=True, exist_ok=True)
        manifest = self.dir / "campaign.json"
        meta = {"fingerprint": sc.fingerprint, "runs": n_runs, "scenario": sc.source,
                "start_time": sc.start_time, "stop_time": sc.stop_time}
        if manifest.exists() and not restart:
            old = json.loads(manifest.read_text())
            if old.get("fingerprint") != sc.fingerprint:
                raise CampaignError(f"{self.dir} holds results of another campaign ({old.get('scenario')}); "
                                    "use another --out or --restart")
        if restart:
            for p in self.parts.glob("*.parquet"):
                p.unlink()
            for name in ("runs.parquet", "timings.parquet", "trajectories.parquet", "sessions.json"):
                (self.dir / name).unlink(missing_ok=True)
        _atomic_write_text(manifest, json.dumps(meta, indent=2) + "\n")

    def _run_parts(self):
        return sorted(self.parts.glob("runs-*.parquet"))

    def finished(self):
        """Run indices held by the parts, except runs lost with their worker (and timed out, if asked): retried."""
        import pyarrow.parquet as pq
        done = set()
        for p in self._run_parts():
            t = pq.read_table(p, columns=["run", "status"]).to_pydict()
            done.update(r for r, s in zip(t["run"], t["status"]) if s not in self.retry and r < self.n_runs)
        return done

    def write_part(self, runs, results):
        import pyarrow as pa
        import pyarrow.parquet as pq
        # written time first: the merge keeps a retried run's latest row
        uid = f"{time.time_ns():020d}-{min(r['run'] for r in runs):07d}-{uuid.uuid4().hex[:8]}"
        by_run = {r["run"]: r for r in runs}
        rows = []
        trajectories = []
        for res in results:
            run = by_run[res["run"]]
            row = {"run": run["run"], "grid": run["grid"], "sample": run["sample"], "status": res["status"],
                   "message": res["message"], **run["columns"],
                   **{f"metric.{k}": v for k, v in res["metrics"].items()},
                   "elapsed_s": res.get("elapsed", float("nan")), "cpu_s": res.get("cpu", float("nan")),
                   "worker": res.get("worker", "")}
            rows.append(row)
            if res.get("trajectory"):
                tr = res["trajectory"]
                n = len(tr["time"])
                trajectories.append({"run": [run["run"]] * n, **{k: list(map(float, v)) for k, v in tr.items()}})
        if trajectories:
            cols = {}
            for t in trajectories:
                for k, v in t.items():
                    cols.setdefault(k, []).extend(v)
            _atomic_parquet(pa.table(cols), self.parts / f"traj-{uid}.parquet", pq)
        names = []
        for row in rows:
            names += [k for k in row if k not in names]
        table = pa.table({k: [row.get(k) for row in rows] for k in names})
        _atomic_parquet(table, self.parts / f"runs-{uid}.parquet", pq)

    def log_session(self, entry):
        """Append one invocation (start, wall time, runs done) to sessions.json (timings stay out of the table)."""
        path = self.dir / "sessions.json"
        sessions = json.loads(path.read_text()) if path.exists() else []
        sessions.append(entry)
        _atomic_write_text(path, json.dumps(sessions, indent=1) + "\n")

    def merge(self, n_runs, var_cols):
        """Write runs.parquet, timings.parquet (and trajectories.parquet); return the runs DataFrame and
        the runs missing. ``var_cols``: the columns of the varied quantities, in scenario order."""
        import pandas as pd
        import pyarrow as pa
        import pyarrow.parquet as pq
        frames, uids = [], []
        for order, p in enumerate(self._run_parts()):           # in the order they were written
            frames.append(pq.read_table(p).to_pandas().assign(_order=order))
            uids.append(p.stem[len("runs-"):])
        if not frames:
            raise CampaignError(f"{self.parts} holds no finished run")
        df = pd.concat(frames, ignore_index=True, sort=False)
        df = df[df["run"] < n_runs]             # a campaign extended and then shrunk again keeps its first runs
        # a run held twice (retried): a finished row over a lost or timed-out one, else the latest
        df["_retried"] = df["status"].isin((LOST, TIMEOUT))
        df = df.sort_values(["run", "_retried", "_order"], ascending=[True, True, False], kind="stable")
        df = df.drop_duplicates("run", keep="first").drop(columns=["_retried", "_order"]).reset_index(drop=True)
        missing = sorted(set(range(n_runs)) - set(df["run"]))
        # column order: fixed, then the varied quantities in scenario order, then metrics in the order the
        # lowest successful run gives them (independent of which worker finished first)
        ok = df[df["status"] == "ok"]
        metric_cols = [c for c in df.columns if c.startswith("metric.")]
        if len(ok):
            first = ok.iloc[0]
            order = [c for c in df.columns if c.startswith("metric.") and not pd.isna(first[c])]
            metric_cols = order + [c for c in metric_cols if c not in order]
        for c in metric_cols:
            df[c] = df[c].astype("float64")
        table_cols = list(META_COLUMNS) + var_cols + metric_cols
        out = df[table_cols].copy()
        out["message"] = out["message"].fillna("")
        _atomic_parquet(pa.Table.from_pandas(out, preserve_index=False), self.dir / "runs.parquet", pq)
        _atomic_parquet(pa.Table.from_pandas(df[["run", *TIMING_COLUMNS]], preserve_index=False),
                        self.dir / "timings.parquet", pq)
        traj = []
        kept = set(uids)
        for p in sorted(self.parts.glob("traj-*.parquet")):
            if p.stem[len("traj-"):] in kept:
                traj.append(pq.read_table(p).to_pandas())
        if traj:
            t = pd.concat(traj, ignore_index=True)
            t = t[t["run"].isin(set(out["run"]))].sort_values(["run", "time"], kind="stable")
            t = t.drop_duplicates(["run", "time"], keep="first").reset_index(drop=True)
            _atomic_parquet(pa.Table.from_pandas(t, preserve_index=False), self.dir / "trajectories.parquet", pq)
        return out, missing


def _atomic_parquet(table, path, pq):
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def _atomic_write_text(path, text):
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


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


class _Cluster:
    """A Client on ``scheduler``, on a scheduler and workers started over SSH on ``ssh`` hosts (the first one
    also runs the scheduler; ``workers`` processes per host), or on a LocalCluster of ``workers`` processes
    (default: cores) listening on the loopback interface only."""

    def __init__(self, scheduler=None, workers=None, tls=None, ssh=None, ssh_options=None, remote_python=None,
                 jobqueue=None):
        from distributed import Client, LocalCluster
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
            with dask.config.set(tls.config() if tls else {}):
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
            # loopback only: a Dask scheduler runs any code its clients send
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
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


def _ship(client, common, sc):
    """Give every worker (also those joining later) the campaign's files; check each worker can run it."""
    m = manifest(common)
    client.register_plugin(m.plugin(), name=m.name)
    addresses = list(client.scheduler_info().get("workers", {}))
    futures = [client.submit(worker.preflight, common, workers=[a], allow_other_workers=False, pure=False,
                             key=f"campaign-preflight-{uuid.uuid4().hex[:8]}") for a in addresses]
    for a, f in zip(addresses, futures):
        problem = f.result()
        if problem:
            raise CampaignError(f"{sc.source}: worker {a}: {problem} (install the package that provides it on "
                                "every worker, or put the module in the scenario's folder)"
                                if "metrics.function" in problem else f"{sc.source}: worker {a}: {problem}")


def run_campaign(sc: Scenario, out_dir, systems, scheduler=None, workers=None, batch_size=None, restart=False,
                 progress=True, client=None, stream=None, target_batch_s=5.0, tls=None, ssh=None, ssh_options=None,
                 remote_python=None, retry_timeouts=False, jobqueue=None):
    """Run (or resume) the campaign; returns a summary dict.

    ``client``: an existing distributed.Client to use (then ``scheduler``/``workers`` are ignored).
    ``tls``: a :class:`Tls` for ``scheduler`` or ``ssh``. ``ssh``: host names; ``ssh_options``: asyncssh's
    connect options (port, username, client_keys, known_hosts). ``jobqueue``: (kind, jobs, options of
    :func:`fmikit.campaign.batch.batch_cluster`). ``retry_timeouts``: run the runs that timed out before again.
    ``target_batch_s``: batches are sized to take about this long (from measured run times), so that the
    scheduling cost per batch (a few ms) is a small fraction and progress is reported often.
    """
    from distributed import as_completed

    planner = Planner(sc, systems)
    common, n_runs = planner.common, sc.n_runs
    store = Store(out_dir, sc, n_runs, restart=restart, retry_timeouts=retry_timeouts)
    done = store.finished()
    pending = [planner.brief(r) for r in range(n_runs) if r not in done]
    prog = Progress(n_runs, already=len(done), stream=stream, enabled=progress)
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    t0 = time.perf_counter()
    n_workers = address = None
    if pending:
        owned = None
        if client is None:
            owned = _Cluster(scheduler, workers, tls=tls, ssh=ssh, ssh_options=ssh_options,
                             remote_python=remote_python, jobqueue=jobqueue)
            client = owned.client
        futures = {}
        try:
            _ship(client, common, sc)
            address = client.scheduler.address
            n_workers = _worker_count(client)
            tag = sc.fingerprint[:8]

            def submit(briefs):
                batch = [planner.run(b["run"]) for b in briefs]
                key = f"campaign-{tag}-{batch[0]['run']}-{uuid.uuid4().hex[:8]}"
                fut = client.submit(worker.run_batch, common, batch, key=key, pure=False)
                futures[fut] = batch
                return fut

            batcher = Batcher(pending, n_workers, batch_size, target_s=target_batch_s)
            # a few batches in flight per worker; later batches are sized from the run times measured
            ac = as_completed([submit(batcher.next()) for _ in range(2 * n_workers) if batcher.left])
            for fut in ac:
                batch = futures.pop(fut)
                try:
                    results = fut.result()
                except Exception as e:  # noqa: BLE001 - KilledWorker and friends: the worker was lost
                    if len(batch) > 1:
                        for r in batch:
                            ac.add(submit([r]))
                        continue
                    msg = " ".join(f"{type(e).__name__}: {e}".split())
                    results = [{"run": batch[0]["run"], "status": LOST, "message": f"worker lost: {msg}",
                                "metrics": {}, "elapsed": float("nan"), "worker": ""}]
                store.write_part(batch, results)
                batcher.measured(batch, results)
                # a worker that joined (or left) since the start changes how many batches are kept in flight
                n_now = _worker_count(client)
                n_workers, batcher.n_workers = max(n_workers, n_now), n_now
                while batcher.left and len(futures) < 2 * n_now:
                    ac.add(submit(batcher.next()))
                failed = sum(r["status"] != "ok" for r in results)
                prog.update(ok=len(results) - failed, failed=failed)
        except KeyboardInterrupt:
            for f in futures:
                f.cancel()
            raise
        finally:
            if owned is not None:
                owned.close()
    wall = time.perf_counter() - t0
    prog.close()
    table, missing = store.merge(n_runs, list(planner.run(0)["columns"]))
    if pending:                                 # a call that only merged finished parts is no session of work
        store.log_session({"started": started, "wall_s": round(wall, 3), "ran": len(pending),
                           "skipped": len(done), "workers": n_workers, "runs": n_runs})
    return {"runs": n_runs, "skipped": len(done), "ran": len(pending), "wall_s": wall,
            "workers": n_workers, "failed": int((table["status"] != "ok").sum()), "missing": missing,
            "timeout": int((table["status"] == TIMEOUT).sum()), "scheduler": address,
            "table": table, "path": str(Path(out_dir) / "runs.parquet")}
