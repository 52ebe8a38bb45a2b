"""A campaign's output folder: its parts, what resume reads of them, and the merge into one table.

* ``campaign.json``     the scenario's fingerprint and size (a resumed campaign must be the same one)
* ``parts/runs-*.parquet``  one file per finished batch (its columns are made where the batch ran,
  :func:`encode_part`), written by the client and renamed into place (atomic): a part is there
  completely or not at all; ``parts/traj-*.parquet`` beside it when the scenario asks for trajectories.
* ``runs.parquet``, ``timings.parquet``, ``trajectories.parquet``: the merge of the parts (:meth:`Store.merge`;
  a large one runs in a fresh Python process, :data:`MERGE_IN_PROCESS_RUNS`).
* ``sessions.json``     one entry per invocation: start, wall time, runs run and skipped, workers

Memory does not grow with the number of runs: resume holds one bit per run (:class:`RunSet`), and the
merge streams, a window of run indices at a time, into row groups of :data:`ROW_GROUP` rows. A table of
at most ROW_GROUP rows is one row group, the file ``pyarrow.parquet.write_table`` writes of the whole
table; a larger one has the same rows, columns, types and metadata in row groups of ROW_GROUP rows.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np

OK, FAILED, TIMEOUT, LOST = "ok", "failed", "timeout", "lost"
META_COLUMNS = ("run", "grid", "sample", "status", "message")
TIMING_COLUMNS = ("elapsed_s", "cpu_s", "worker")
#: rows per row group of the merged tables (the layout of the files: a smaller one changes their bytes)
ROW_GROUP = 1 << 16
#: runs the merge takes from the parts at a time, as pandas frames (their copies are the merge's peak;
#: the row group of arrow tables they fill is a fraction of it)
MERGE_WINDOW = ROW_GROUP // 8
#: a merge of more runs runs in a fresh Python process: its memory is then flat in the number of runs
#: (measured: 10^5 and 10^6 runs peak alike), while in the client it adds to the heap the run loop left,
#: and the client returns to the memory of its run loop
MERGE_IN_PROCESS_RUNS = ROW_GROUP
#: rows of trajectories one part holds at most: a batch of runs that record trajectories is smaller
PART_TRAJECTORY_ROWS = 1 << 18
#: missing runs listed by the merge's summary (the count is complete)
MISSING_LISTED = 1000


def run_cost(run) -> float:
    """Relative cost of a run (a dict with its macro ``step``): its number of macro steps, per unit of time."""
    return 1.0 / run["step"]


class CampaignError(RuntimeError):
    """The campaign cannot run (e.g. the output folder holds another campaign)."""


class RunSet:
    """A set of run indices 0..n-1 as one bit each (the finished runs of a campaign of 10^7 runs: 1.25 MB)."""

    _BITS = np.array([bin(i).count("1") for i in range(256)], dtype=np.int64)

    def __init__(self, n: int):
        self.n = n
        self.bits = bytearray((n + 7) // 8)

    def __contains__(self, r: int) -> bool:
        return bool(self.bits[r >> 3] >> (r & 7) & 1)

    def update(self, runs) -> None:
        runs = np.asarray(runs, dtype=np.int64)
        runs = runs[(runs >= 0) & (runs < self.n)]
        view = np.frombuffer(self.bits, dtype=np.uint8)
        np.bitwise_or.at(view, runs >> 3, (1 << (runs & 7)).astype(np.uint8))

    def __len__(self) -> int:
        return int(self._BITS[np.frombuffer(self.bits, dtype=np.uint8)].sum()) if self.n else 0

    def last_missing(self) -> int | None:
        """The highest index not in the set (None: all are)."""
        r = self.n - 1
        while r >= 0:
            if self.bits[r >> 3] == 0xFF:                   # a full byte: skip its eight runs
                r = (r & ~7) - 1
            elif r not in self:
                return r
            else:
                r -= 1
        return None


# ----------------------------------------------------------------------------------------------------------
# Parts
# ----------------------------------------------------------------------------------------------------------

def encode_part(runs, results, cost=None):
    """A finished batch as the worker returns it, in plain Python (a worker needs no pyarrow): {"runs":
    {column: values} (one row per result, in the results' order), "trajectories": {column: values} or
    None, "first": lowest run, "count", "failed" (results not ok), "seconds" (the measured run times),
    "cost" (``cost(run)`` summed over the measured runs, for sizing later batches)}. ``runs``: the run dicts
    of the planner; ``results``: what the worker made of each (status, message, metrics, elapsed, cpu,
    worker, trajectory)."""
    by_run = {r["run"]: r for r in runs}
    rows, trajectories = [], []
    seconds = c = 0.0
    for res in results:
        run = by_run[res["run"]]
        rows.append({"run": run["run"], "grid": run["grid"], "sample": run["sample"], "status": res["status"],
                     "message": res["message"], **run["columns"],
                     **{f"metric.{k}": v for k, v in res["metrics"].items()},
                     "elapsed_s": res.get("elapsed", float("nan")), "cpu_s": res.get("cpu", float("nan")),
                     "worker": res.get("worker", "")})
        if res.get("trajectory"):
            tr = res["trajectory"]
            n = len(tr["time"])
            trajectories.append({"run": [run["run"]] * n, **{k: list(map(float, v)) for k, v in tr.items()}})
        e = res.get("elapsed")
        if e is not None and e == e and cost is not None:
            seconds += e
            c += cost(run)
    traj = None
    if trajectories:
        traj = {}
        for t in trajectories:
            for k, v in t.items():
                traj.setdefault(k, []).extend(v)
    names = []
    for row in rows:
        names += [k for k in row if k not in names]
    return {"runs": {k: [row.get(k) for row in rows] for k in names}, "trajectories": traj,
            "first": min(r["run"] for r in results), "count": len(results),
            "failed": sum(r["status"] != OK for r in results), "seconds": seconds, "cost": c}


def _atomic_parquet(columns, path):
    import pyarrow as pa
    import pyarrow.parquet as pq
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(pa.table(columns), tmp)
    os.replace(tmp, path)


def _atomic_write_text(path, text):
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _run_range(path, pq):
    """(lowest, highest) run index of a part, from its footer's statistics (its run column if it has none)."""
    md = pq.read_metadata(path)
    lo = hi = None
    column = md.schema.names.index("run")
    for g in range(md.num_row_groups):
        st = md.row_group(g).column(column).statistics
        if st is None or not st.has_min_max:
            runs = pq.read_table(path, columns=["run"])["run"].to_numpy()
            return (int(runs.min()), int(runs.max())) if len(runs) else (0, -1), md
        lo = st.min if lo is None else min(lo, st.min)
        hi = st.max if hi is None else max(hi, st.max)
    return (lo, hi) if lo is not None else (0, -1), md


class _RowGroups:
    """A Parquet file written in row groups of exactly ROW_GROUP rows, from tables of any size in order;
    the first table's schema is the file's."""

    def __init__(self, path, pa, pq):
        self.path, self.pa, self.pq = path, pa, pq
        self.tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        self.writer = self.schema = None
        self.pending, self.rows = [], 0

    def add(self, table):
        if self.schema is None:
            self.schema = table.schema
        elif not table.schema.equals(self.schema):
            table = table.cast(self.schema)
        self.pending.append(table)
        self.rows += table.num_rows
        while self.rows >= ROW_GROUP:
            self._write(ROW_GROUP)

    def _write(self, n):
        t = self.pa.concat_tables(self.pending)
        head, rest = t.slice(0, n), t.slice(n)
        if self.writer is None:
            self.writer = self.pq.ParquetWriter(self.tmp, self.schema)
        self.writer.write_table(head)
        self.pending, self.rows = ([rest] if rest.num_rows else []), rest.num_rows

    def close(self):
        if self.rows:
            self._write(self.rows)
        if self.writer is None:
            return False
        self.writer.close()
        os.replace(self.tmp, self.path)
        return True


class Store:
    def __init__(self, out_dir, sc, n_runs, restart=False, retry_timeouts=False):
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
        return _run_part_files(self.parts)

    def finished(self) -> RunSet:
        """The runs the parts hold, except runs lost with their worker (and timed out, if asked): retried."""
        import pyarrow.compute as pc
        import pyarrow.parquet as pq
        done = RunSet(self.n_runs)
        for p in self._run_parts():
            t = pq.read_table(p, columns=["run", "status"])
            keep = pc.invert(pc.is_in(t["status"], value_set=__import__("pyarrow").array(list(self.retry))))
            done.update(t["run"].filter(keep).to_numpy())
        return done

    def write_part(self, part):
        """Write a batch's part (:func:`encode_part`): trajectories first, so a runs part never lacks its own."""
        # written time first: the merge keeps a retried run's latest row
        uid = f"{time.time_ns():020d}-{part['first']:07d}-{uuid.uuid4().hex[:8]}"
        if part.get("trajectories"):
            _atomic_parquet(part["trajectories"], self.parts / f"traj-{uid}.parquet")
        _atomic_parquet(part["runs"], self.parts / f"runs-{uid}.parquet")

    def log_session(self, entry):
        """Append one invocation (start, wall time, runs done) to sessions.json (timings stay out of the table)."""
        path = self.dir / "sessions.json"
        sessions = json.loads(path.read_text()) if path.exists() else []
        sessions.append(entry)
        _atomic_write_text(path, json.dumps(sessions, indent=1) + "\n")

    # -- merge ----------------------------------------------------------------------------------------------

    def merge(self, n_runs, var_cols, fresh_process=None):
        """Write runs.parquet, timings.parquet (and trajectories.parquet) from the parts; returns {"rows",
        "failed", "timeout", "missing" (the first MISSING_LISTED runs no part holds), "n_missing"}.
        ``var_cols``: the columns of the varied quantities, in scenario order.

        Each run once: a finished row over a lost or timed-out one, else the latest written. Columns: fixed,
        then the varied quantities, then the metrics in the order the lowest successful run gives them.

        ``fresh_process``: merge in a new Python process (default: for more than MERGE_IN_PROCESS_RUNS
        runs). What it measured is kept in ``self.last_merge``: {"fresh_process", "peak_rss_mb"}."""
        if fresh_process is None:
            fresh_process = n_runs > MERGE_IN_PROCESS_RUNS
        proc = self._merge_process(n_runs, var_cols) if fresh_process and sys.executable else None
        if proc is None:                        # asked to merge here, or no interpreter to start
            summary = merge_parts(self.dir, n_runs, var_cols, MERGE_WINDOW)
            self.last_merge = {"fresh_process": False, "peak_rss_mb": _peak_rss_mb()}
            return summary
        try:
            answer = json.loads(proc.stdout.strip().splitlines()[-1])
        except (IndexError, ValueError):
            last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            raise CampaignError(f"the merge process ({sys.executable}) exited with status {proc.returncode}: "
                                f"{last}") from None
        if "error" in answer:
            raise CampaignError(answer["error"])
        self.last_merge = {"fresh_process": True, "peak_rss_mb": answer["peak_rss_mb"]}
        return answer["summary"]

    def _merge_process(self, n_runs, var_cols):
        """The finished merge process (subprocess.CompletedProcess), or None if it could not be started."""
        request = json.dumps({"out_dir": str(self.dir), "n_runs": n_runs, "var_cols": list(var_cols),
                              "window": MERGE_WINDOW})
        package_root = str(Path(__file__).resolve().parent.parent.parent)      # the folder that holds fmikit/
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package_root, os.environ.get("PYTHONPATH")])))
        try:
            return subprocess.run([sys.executable, "-c", _MERGE_MAIN], input=request, capture_output=True,
                                  text=True, env=env)
        except OSError:
            return None


def _run_part_files(parts_dir):
    """The runs parts of a campaign, in the order they were written (their names begin with the time)."""
    return sorted(Path(parts_dir).glob("runs-*.parquet"))


def _peak_rss_mb():
    """This process's peak resident set [MB] (None where the resource module is missing: Windows)."""
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10      # bytes on macOS, KiB elsewhere


#: the merge process's program: the request (JSON) on stdin, {"summary", "peak_rss_mb"} or {"error"} on stdout
_MERGE_MAIN = """
import json, sys
from fmikit.campaign import store
r = json.loads(sys.stdin.read())
try:
    summary = store.merge_parts(r["out_dir"], r["n_runs"], r["var_cols"], r["window"])
except store.CampaignError as e:
    print(json.dumps({"error": str(e)}))
else:
    print(json.dumps({"summary": summary, "peak_rss_mb": store._peak_rss_mb()}))
"""


def merge_parts(out_dir, n_runs, var_cols, window=None):
    """:meth:`Store.merge` in this process, over the parts in ``out_dir``/parts, ``window`` runs at a time
    (default MERGE_WINDOW)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    out_dir = Path(out_dir)
    window = window or MERGE_WINDOW
    index, metric_names = [], []
    for order, p in enumerate(_run_part_files(out_dir / "parts")):           # in the order they were written
        (lo, hi), md = _run_range(p, pq)
        index.append((order, p, lo, hi))
        metric_names += [c for c in md.schema.names if c.startswith("metric.") and c not in metric_names]
    if not index:
        raise CampaignError(f"{out_dir / 'parts'} holds no finished run")
    first = _first_ok(index, pq)
    order = [] if first is None else [c for c in metric_names if c in first and not _isna(first[c])]
    metric_cols = order + [c for c in metric_names if c not in order]
    table_cols = list(META_COLUMNS) + list(var_cols) + metric_cols
    runs_out = _RowGroups(out_dir / "runs.parquet", pa, pq)
    timings_out = _RowGroups(out_dir / "timings.parquet", pa, pq)
    summary = {"rows": 0, "failed": 0, "timeout": 0, "missing": [], "n_missing": 0}
    parts = _Parts([(p, lo, hi) for _, p, lo, hi in index])
    for a in range(0, n_runs, window):
        b = min(a + window, n_runs)
        df = _kept_rows(parts.window(a, b))
        present = RunSet(b - a)
        present.update(df["run"].to_numpy() - a)
        n_missing = (b - a) - len(present)
        summary["n_missing"] += n_missing
        if n_missing and len(summary["missing"]) < MISSING_LISTED:
            summary["missing"] += [r for r in range(a, b)
                                   if r - a not in present][:MISSING_LISTED - len(summary["missing"])]
        if not len(df):
            continue
        out = df.reindex(columns=table_cols)
        for c in metric_cols:
            out[c] = out[c].astype("float64")
        out["message"] = out["message"].fillna("")
        summary["rows"] += len(out)
        summary["failed"] += int((out["status"] != OK).sum())
        summary["timeout"] += int((out["status"] == TIMEOUT).sum())
        runs_out.add(pa.Table.from_pandas(out, preserve_index=False))
        timings_out.add(pa.Table.from_pandas(df.reindex(columns=["run", *TIMING_COLUMNS]), preserve_index=False))
    if not runs_out.close():
        raise CampaignError(f"{out_dir / 'parts'} holds no run of 0..{n_runs - 1}")
    timings_out.close()
    _merge_trajectories(out_dir, n_runs, {p.stem[len("runs-"):] for _, p, _, _ in index}, pa, pq)
    return summary


def _merge_trajectories(out_dir, n_runs, kept, pa, pq):
    import pandas as pd
    index = []
    for p in sorted((out_dir / "parts").glob("traj-*.parquet")):
        if p.stem[len("traj-"):] in kept:           # a part whose runs part was never written is no result
            (lo, hi), md = _run_range(p, pq)
            index.append((p, lo, hi, md.num_rows))
    if not index:
        return
    # windows of about ROW_GROUP rows: every run of a scenario has the same number of rows
    p, lo, hi, rows = index[0]
    per_run = max(1, rows // max(1, len(set(pq.read_table(p, columns=["run"])["run"].to_pylist()))))
    width = max(1, ROW_GROUP // per_run)
    out = _RowGroups(out_dir / "trajectories.parquet", pa, pq)
    parts = _Parts([(p, lo, hi) for p, lo, hi, _ in index])
    for a in range(0, n_runs, width):
        frames = [f for _, f in parts.window(a, min(a + width, n_runs))]
        if not frames:
            continue
        t = pd.concat(frames, ignore_index=True).sort_values(["run", "time"], kind="stable")
        t = t.drop_duplicates(["run", "time"], keep="first").reset_index(drop=True)
        if len(t):
            out.add(pa.Table.from_pandas(t, preserve_index=False))
    out.close()


class _Parts:
    """Parts read a window of run indices at a time, in increasing windows: each part is read once, kept
    (its rows sorted by run, their order within a run kept) while later windows may need it, then dropped."""

    def __init__(self, index):
        self.index = sorted(((lo, hi, k, p) for k, (p, lo, hi) in enumerate(index)), key=lambda x: x[0])
        self.next = 0
        self.open = {}                                  # k -> (hi, DataFrame)

    def window(self, a, b):
        """[(part's position in the index, its rows of runs a..b-1)], in the index's order."""
        import pyarrow.parquet as pq
        while self.next < len(self.index) and self.index[self.next][0] < b:
            lo, hi, k, p = self.index[self.next]
            self.next += 1
            if hi >= a:
                df = pq.read_table(p).to_pandas()
                self.open[k] = hi, df.sort_values("run", kind="stable").reset_index(drop=True)
        out = []
        for k in sorted(self.open):
            hi, df = self.open[k]
            runs = df["run"].to_numpy()
            i, j = runs.searchsorted(a), runs.searchsorted(b)
            if j > i:
                out.append((k, df.iloc[i:j]))
            if hi < b:                                  # no later window needs it
                del self.open[k]
        return out


def _kept_rows(frames):
    """The rows of a window's parts [(order, rows)], each run once (a DataFrame sorted by run)."""
    import pandas as pd
    if not frames:
        return pd.DataFrame({"run": pd.Series([], dtype="int64"), "status": pd.Series([], dtype="str")})
    df = pd.concat([f.assign(_order=k) for k, f in frames], ignore_index=True, sort=False)
    # a run held twice (retried): a finished row over a lost or timed-out one, else the latest
    df["_retried"] = df["status"].isin((LOST, TIMEOUT))
    df = df.sort_values(["run", "_retried", "_order"], ascending=[True, True, False], kind="stable")
    return df.drop_duplicates("run", keep="first").drop(columns=["_retried", "_order"]).reset_index(drop=True)


def _first_ok(index, pq):
    """The row (a dict) of the lowest run whose kept row is successful, or None."""
    import pyarrow.compute as pc
    lower = -1
    while True:
        candidate = None
        for _, p, lo, hi in index:
            if hi > lower:
                t = pq.read_table(p, columns=["run", "status"])
                runs = t["run"].filter(pc.and_(pc.equal(t["status"], OK), pc.greater(t["run"], lower)))
                if len(runs):
                    m = pc.min(runs).as_py()
                    candidate = m if candidate is None else min(candidate, m)
        if candidate is None:
            return None
        rows = []
        for order, p, lo, hi in index:
            if lo <= candidate <= hi:
                df = pq.read_table(p).to_pandas()
                rows.append((order, df[df["run"] == candidate]))
        kept = _kept_rows(rows)
        if len(kept) and kept["status"].iloc[0] == OK:
            return kept.iloc[0].to_dict()
        lower = candidate


def _isna(x):
    import pandas as pd
    return bool(pd.isna(x))
