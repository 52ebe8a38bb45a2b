"""The campaign's output folder: parts, resume and the streaming merge (no FMU, no Dask).

The merge reads the parts a window of store.MERGE_WINDOW run indices at a time and writes row groups of
store.ROW_GROUP rows. Against the one-shot merge (every part in one pandas table, sorted, each run once: the rule the
merge had before it streamed, written out here as the reference): the same file bit for bit when the
table fits one row group, the same table in row groups of ROW_GROUP rows when it does not.
"""
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from fmikit.campaign import store as S

VAR_COLS = ["fmu.plant", "step", "system.controller", "draw.plant.m1", "param.plant.m1", "param.plant.on"]
METRICS = ("iae1", "iae2", "t_adj1")


def _run(r):
    return {"run": r, "grid": r % 4, "sample": r // 4, "step": (1e-3, 5e-4)[r % 2],
            "columns": {"fmu.plant": "ab" * 32, "step": (1e-3, 5e-4)[r % 2],
                        "system.controller": ("proposed", "sfsmc21")[(r // 2) % 2], "draw.plant.m1": 1 + r / 1000,
                        "param.plant.m1": 0.5 * (1 + r / 1000), "param.plant.on": bool(r % 3)}}


def _result(r, status, seed=0, trajectory=True):
    ok = status == S.OK
    metrics = {} if status in (S.LOST, S.TIMEOUT) else {k: r + i / 7 + seed for i, k in enumerate(METRICS)}
    if status == S.FAILED and r % 2:
        metrics = {}                                   # a failure before the metrics: no metric columns
    return {"run": r, "status": status, "message": "" if ok else f"{status}: run {r}", "metrics": metrics,
            "elapsed": 0.01 * r, "cpu": 0.005 * r, "worker": f"host:{seed}",
            "trajectory": {"time": np.arange(3) * 0.1, "plant.q1": np.arange(3) + r} if ok and trajectory else None}


def _campaign(tmp_path, n_runs):
    """Parts of a campaign of n_runs in the shapes a real one leaves: batches in handing-out order (not by
    run), failures, a batch whose runs all failed before their metrics (no metric column), lost and
    timed-out runs retried later, a run never finished (missing)."""
    sc = SimpleNamespace(fingerprint="f" * 64, source="scenario.toml", start_time=0.0, stop_time=1.0)
    store = S.Store(tmp_path / "out", sc, n_runs)
    rng = np.random.default_rng(3)
    order = [r for r in rng.permutation(n_runs).tolist() if r != n_runs - 2]     # n_runs - 2: missing
    retried = []
    for k in range(0, len(order), 11):
        batch = order[k:k + 11]
        statuses = [S.FAILED if k == 11 else rng.choice([S.OK, S.OK, S.OK, S.FAILED, S.LOST, S.TIMEOUT])
                    for _ in batch]
        results = [_result(r, st) for r, st in zip(batch, statuses)]
        if k == 11:
            results = [dict(res, metrics={}) for res in results]
        store.write_part(S.encode_part([_run(r) for r in batch], results, S.run_cost))
        retried += [r for r, st in zip(batch, statuses) if st in (S.LOST, S.TIMEOUT)]
    for k in range(0, len(retried), 5):                # the retries, some lost again
        batch = retried[k:k + 5]
        results = [_result(r, S.LOST if r % 5 == 0 else S.OK, seed=1) for r in batch]
        store.write_part(S.encode_part([_run(r) for r in batch], results, S.run_cost))
    return store, len(retried)


def _one_shot(store, n_runs, var_cols):
    """The reference: the merge as one pandas table (runs.parquet, timings.parquet, trajectories.parquet)."""
    frames, uids = [], []
    for order, p in enumerate(sorted(store.parts.glob("runs-*.parquet"))):
        frames.append(pq.read_table(p).to_pandas().assign(_order=order))
        uids.append(p.stem[len("runs-"):])
    df = pd.concat(frames, ignore_index=True, sort=False)
    df = df[df["run"] < n_runs]
    df["_retried"] = df["status"].isin((S.LOST, S.TIMEOUT))
    df = df.sort_values(["run", "_retried", "_order"], ascending=[True, True, False], kind="stable")
    df = df.drop_duplicates("run", keep="first").drop(columns=["_retried", "_order"]).reset_index(drop=True)
    ok = df[df["status"] == "ok"]
    metric_cols = [c for c in df.columns if c.startswith("metric.")]
    first = ok.iloc[0]
    order = [c for c in df.columns if c.startswith("metric.") and not pd.isna(first[c])]
    metric_cols = order + [c for c in metric_cols if c not in order]
    for c in metric_cols:
        df[c] = df[c].astype("float64")
    out = df[list(S.META_COLUMNS) + var_cols + metric_cols].copy()
    out["message"] = out["message"].fillna("")
    traj = pd.concat([pq.read_table(p).to_pandas() for p in sorted(store.parts.glob("traj-*.parquet"))
                      if p.stem[len("traj-"):] in set(uids)], ignore_index=True)
    traj = traj[traj["run"].isin(set(out["run"]))].sort_values(["run", "time"], kind="stable")
    traj = traj.drop_duplicates(["run", "time"], keep="first").reset_index(drop=True)
    return {"runs.parquet": pa.Table.from_pandas(out, preserve_index=False),
            "timings.parquet": pa.Table.from_pandas(df[["run", *S.TIMING_COLUMNS]], preserve_index=False),
            "trajectories.parquet": pa.Table.from_pandas(traj, preserve_index=False)}, out


@pytest.mark.parametrize("merge_window, fresh_process", [(S.MERGE_WINDOW, False), (7, False), (7, True)])
def test_the_streaming_merge_writes_the_one_shot_merge_bit_for_bit(tmp_path, monkeypatch, merge_window,
                                                                   fresh_process):
    """Whatever the runs the merge takes at a time (a window of 7 runs: 43 windows filling one row group), in
    the client's process or in a fresh one (as a merge of more than MERGE_IN_PROCESS_RUNS runs is)."""
    n_runs = 300
    store, n_retried = _campaign(tmp_path, n_runs)
    expected, out = _one_shot(store, n_runs, VAR_COLS)
    monkeypatch.setattr(S, "MERGE_WINDOW", merge_window)
    summary = store.merge(n_runs, VAR_COLS, fresh_process=fresh_process)
    assert store.last_merge["fresh_process"] is fresh_process and store.last_merge["peak_rss_mb"] > 0
    reached = {"retried": n_retried, "failed": int((out["status"] == "failed").sum()),
               "lost": int((out["status"] == "lost").sum()), "parts": len(list(store.parts.glob("runs-*")))}
    assert reached["retried"] >= 20 and reached["failed"] >= 20 and reached["lost"] >= 1 and reached["parts"] >= 30
    for name, table in expected.items():
        ref = tmp_path / f"ref-{name}"
        pq.write_table(table, ref)
        assert (store.dir / name).read_bytes() == ref.read_bytes(), name
    assert summary == {"rows": n_runs - 1, "failed": int((out["status"] != "ok").sum()),
                       "timeout": int((out["status"] == "timeout").sum()), "missing": [n_runs - 2], "n_missing": 1}


def test_a_merge_in_a_fresh_process_raises_the_merge_s_own_error(tmp_path):
    sc = SimpleNamespace(fingerprint="f" * 64, source="scenario.toml", start_time=0.0, stop_time=1.0)
    store = S.Store(tmp_path / "out", sc, 10)
    with pytest.raises(S.CampaignError, match="holds no finished run"):
        store.merge(10, VAR_COLS, fresh_process=True)
    assert not (store.dir / "runs.parquet").exists()


def test_a_large_merge_runs_in_a_fresh_process(tmp_path, monkeypatch):
    """More than MERGE_IN_PROCESS_RUNS runs, and only then: the merge's memory is not the client's."""
    monkeypatch.setattr(S, "MERGE_IN_PROCESS_RUNS", 100)
    store, _ = _campaign(tmp_path, 300)
    store.merge(300, VAR_COLS)
    assert store.last_merge["fresh_process"] is True
    monkeypatch.setattr(S, "MERGE_IN_PROCESS_RUNS", 300)
    store.merge(300, VAR_COLS)
    assert store.last_merge["fresh_process"] is False


def test_a_table_larger_than_a_row_group_is_the_same_table_in_row_groups(tmp_path, monkeypatch):
    n_runs = 300
    store, _ = _campaign(tmp_path, n_runs)
    expected, _ = _one_shot(store, n_runs, VAR_COLS)
    monkeypatch.setattr(S, "ROW_GROUP", 16)
    store.merge(n_runs, VAR_COLS)
    for name, table in expected.items():
        f = pq.ParquetFile(store.dir / name)
        sizes = [f.metadata.row_group(g).num_rows for g in range(f.metadata.num_row_groups)]
        assert sizes[:-1] == [16] * (len(sizes) - 1) and 0 < sizes[-1] <= 16 and sum(sizes) == table.num_rows
        got = f.read()
        assert got.schema.equals(table.schema, check_metadata=True), name
        assert got.equals(table), name


def test_resume_reads_the_finished_runs_as_one_bit_each(tmp_path):
    n_runs = 300
    store, _ = _campaign(tmp_path, n_runs)
    frames = pd.concat([pq.read_table(p).to_pandas() for p in store.parts.glob("runs-*.parquet")])
    for retry in ((S.LOST,), (S.LOST, S.TIMEOUT)):
        store.retry = retry
        done = store.finished()
        expected = set(frames.loc[~frames["status"].isin(retry), "run"])
        assert len(done) == len(expected) and all((r in done) == (r in expected) for r in range(n_runs))
        assert done.last_missing() == max(set(range(n_runs)) - expected)
    assert len(store.finished().bits) == math.ceil(n_runs / 8)


@pytest.mark.parametrize("runs", [[0], [5, 3, 9, 1000000, 2], list(range(4096)), [7] * 3])
def test_a_task_carries_its_run_indices_in_a_few_bytes_each(runs):
    from fmikit.campaign import worker
    packed = worker.pack_runs(runs)
    assert worker.unpack_runs(packed) == runs and isinstance(packed, bytes)
    assert len(packed) <= 32 + 2 * len(runs) if len(runs) > 100 else True
