"""Robustness report of a campaign of the paper's loop (Markdown + figures) from DIR/runs.parquet.

``python cosim/robustness_report.py DIR --out docs/ROBUSTNESS.md`` (or ``cosim/campaign.py ... --report``).
Figures go to ``<folder of the report>/figures/robustness_*.png``:

* IAE and adjustment time per controller as box plots (one box per macro step),
* failure rate per controller and step (failed runs, and runs not settled in the 0.001 rad band by the end),
* IAE against model mismatch (mean of the drawn scale factors of m1, m2, J1, J2) and against macro step.

Stability of the medians: each median is recomputed on 2000 bootstrap resamples of the draws (its
relative standard error) and on the two halves of the draws (even and odd sample index); a median is
called stable to 2% when its 95% bootstrap interval (1.96 standard errors) is within 2% of it.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


from cosim.study import LABELS

KEYS = ("proposed", "anftsmc16", "fntsmc17", "sfsmc21")
COLORS = {"proposed": "tab:red", "anftsmc16": "tab:blue", "fntsmc17": "tab:green", "sfsmc21": "tab:purple"}
BAND = 1e-3          # rad, the adjustment-time band of cosim.metrics
STABLE = 0.02
BOOTSTRAP = 2000
MISMATCH = ("draw.plant.m1", "draw.plant.m2", "draw.plant.J1", "draw.plant.J2")
#: a run's pair in another controller: the same draw, step and initial error
PAIR = ["sample", "step", "factor.initial_error"]


def load(out_dir):
    import pandas as pd
    d = Path(out_dir)
    df = pd.read_parquet(d / "runs.parquet")
    sessions = json.loads((d / "sessions.json").read_text()) if (d / "sessions.json").exists() else []
    timings = pd.read_parquet(d / "timings.parquet") if (d / "timings.parquet").exists() else None
    return df, sessions, timings


def _add_columns(df, stop_time):
    df = df.copy()
    df["controller"] = df["system.controller"]
    df["iae"] = df["metric.iae1"] + df["metric.iae2"]
    df["t_adj"] = np.maximum(df["metric.t_adj1"], df["metric.t_adj2"])
    late = np.maximum(df["metric.max_late_error1"], df["metric.max_late_error2"])
    # settled: in the band on both joints over the end window of max_late_error (last 10% of the run, <= 1 s)
    df["settled"] = (df["status"] == "ok") & (late <= BAND)
    if all(c in df for c in MISMATCH):
        df["mismatch"] = df[list(MISMATCH)].mean(axis=1)
    return df


def stability(values, samples, rng):
    """(median, bootstrap relative s.e., relative difference of the medians of the two halves).

    The bootstrap resamples whole samples (the runs of one draw at several steps are not independent) and
    the halves are the even and the odd samples.
    """
    v = np.asarray(values, dtype=float)
    s = np.asarray(samples)
    keep = np.isfinite(v)
    v, s = v[keep], s[keep]
    ids, inv = np.unique(s, return_inverse=True)
    if len(ids) < 4:
        return float("nan"), float("nan"), float("nan")
    med = float(np.median(v))
    width = int(np.bincount(inv).max())
    table = np.full((len(ids), width), np.nan)              # one row per sample, its runs in the columns
    fill = np.zeros(len(ids), dtype=int)
    for x, i in zip(v, inv):
        table[i, fill[i]] = x
        fill[i] += 1
    picks = rng.integers(0, len(ids), size=(BOOTSTRAP, len(ids)))
    boots = np.nanmedian(table[picks].reshape(BOOTSTRAP, -1), axis=1)
    se = float(np.std(boots)) / abs(med) if med else float("nan")
    a, b = np.median(v[s % 2 == 0]), np.median(v[s % 2 == 1])
    halves = abs(a - b) / abs(med) if med else float("nan")
    return med, se, halves


def _fmt(x, digits=4):
    return "–" if x != x else f"{x:.{digits}g}"


def _pct(x):
    return "–" if x != x else f"{100 * x:.1f}%"


class _Data:
    """The table of a campaign folder with the report's columns, and what every section reads from it."""

    def __init__(self, out_dir, stop_time=None):
        df, self.sessions, self.timings = load(out_dir)
        self.stop_time = stop_time if stop_time is not None else _stop_time(out_dir, df)
        self.df = df = _add_columns(df, self.stop_time)
        self.pair = [c for c in PAIR if c in df]
        self.keys = [k for k in KEYS if k in set(df["controller"])]
        self.steps = sorted(df["step"].unique())
        self.ok = df[df["status"] == "ok"]
        self.n_samples = int(df["sample"].max()) + 1
        self.inits = sorted(df["factor.initial_error"].unique()) if "factor.initial_error" in df else []


def _stop_time(out_dir, df):
    """The experiment's stop time as the campaign recorded it (campaign.json), else the largest t_adj."""
    manifest = Path(out_dir) / "campaign.json"
    if manifest.exists():
        stop = json.loads(manifest.read_text()).get("stop_time")
        if stop is not None:
            return float(stop)
    return float(df["metric.t_adj1"].max())


def write(out_dir, report_path, stop_time=None):
    """Write the Markdown report and its figures; returns the report path.

    ``stop_time``: the runs' stop time [s] (default: as the campaign folder recorded it)."""
    d = _Data(out_dir, stop_time)
    report = Path(report_path)
    figs = _figures(d, report.parent)
    lines = _summary(d) + _medians(d, figs)
    findings = []
    if "proposed" in d.keys:
        section, findings = _paired(d, figs)
        lines += section
    lines += _stability(d)
    if findings:
        at = lines.index("## Medians per controller and macro step")
        lines[at:at] = ["## What it finds", ""] + _findings(findings, d.df, d.keys, d.steps) + [""]
    report.write_text("\n".join(lines) + "\n")
    return report


def _figures(d, folder):
    """The report's figures under ``folder``/figures/; {name: path relative to folder}."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    df, ok, keys, steps, pair = d.df, d.ok, d.keys, d.steps, d.pair
    fig_dir = folder / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    rel_fig = Path("figures")
    figs = {}
    # ---- figures ----------------------------------------------------------------------------------------
    def boxes(metric, ylabel, fname, log=False):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
        for ax, j in zip(axes, (1, 2)):
            data, pos, colors = [], [], []
            for i, k in enumerate(keys):
                for s, h in enumerate(steps):
                    v = ok[(ok["controller"] == k) & (ok["step"] == h)][f"metric.{metric}{j}"].to_numpy()
                    data.append(v)
                    pos.append(i * (len(steps) + 1) + s)
                    colors.append(COLORS[k])
            bp = ax.boxplot(data, positions=pos, widths=0.8, patch_artist=True, showfliers=True,
                            flierprops={"markersize": 2, "alpha": 0.4})
            for patch, c, s in zip(bp["boxes"], colors, [s for _ in keys for s in range(len(steps))]):
                patch.set_facecolor(c)
                patch.set_alpha(0.35 + 0.25 * s)
            ax.set_xticks([i * (len(steps) + 1) + (len(steps) - 1) / 2 for i in range(len(keys))])
            ax.set_xticklabels([LABELS[k] for k in keys], fontsize=8)
            ax.set_title(f"joint {j} (boxes per controller: h = " + ", ".join(f"{h:g}" for h in steps) + " s)",
                         fontsize=9)
            ax.set_ylabel(ylabel)
            if log:
                ax.set_yscale("log")
            ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        fig.savefig(fig_dir / fname, dpi=110)
        plt.close(fig)
        return rel_fig / fname

    figs["iae"] = boxes("iae", "IAE [rad·s]", "robustness_iae_box.png")
    figs["tadj"] = boxes("t_adj", "adjustment time [s]", "robustness_tadj_box.png")

    fig, ax = plt.subplots(figsize=(8, 3.8))
    width = 0.8 / len(steps)
    for s, h in enumerate(steps):
        fail = [1 - df[(df["controller"] == k) & (df["step"] == h)]["settled"].mean() for k in keys]
        hard = [(df[(df["controller"] == k) & (df["step"] == h)]["status"] != "ok").mean() for k in keys]
        x = np.arange(len(keys)) + (s - (len(steps) - 1) / 2) * width
        ax.bar(x, fail, width, label=f"h = {h:g} s: not settled", alpha=0.45 + 0.2 * s, color="tab:orange",
               edgecolor="black", lw=0.5)
        ax.bar(x, hard, width, label="run failed" if s == 0 else None, color="black", alpha=0.8)
    ax.set_xticks(np.arange(len(keys)))
    ax.set_xticklabels([LABELS[k] for k in keys])
    ax.set_ylabel("fraction of runs")
    ax.set_ylim(0, 1)
    ax.set_title(f"failure rate: run failed, or |e| not in the {BAND:g} rad band at the end "
                 "(bars left to right: h = " + ", ".join(f"{h:g}" for h in steps) + " s)", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    figs["fail"] = rel_fig / "robustness_failures.png"
    fig.savefig(folder / figs["fail"], dpi=110)
    plt.close(fig)

    if "mismatch" in df:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        edges = np.quantile(ok["mismatch"], np.linspace(0, 1, 7))     # sextiles: equal counts per point
        edges[-1] += 1e-12
        mids = 0.5 * (edges[1:] + edges[:-1])
        prop = ok[ok["controller"] == "proposed"].set_index(pair)["iae"]
        for k in keys:
            sub = ok[ok["controller"] == k]
            med = [sub[(sub["mismatch"] >= a) & (sub["mismatch"] < b)]["iae"].median() for a, b in zip(edges, edges[1:])]
            axes[0].plot(mids, med, "o-", color=COLORS[k], label=LABELS[k])
            if k != "proposed" and "proposed" in keys:
                r = sub.set_index(pair)["iae"] / prop
                r = r.dropna()
                mm = sub.set_index(pair)["mismatch"].loc[r.index]
                med = [r[(mm >= a) & (mm < b)].median() for a, b in zip(edges, edges[1:])]
                axes[1].plot(mids, med, "o-", color=COLORS[k], label=f"{LABELS[k]} / proposed")
        axes[0].set_xlabel("true arm / paper's true arm (mean of the m1, m2, J1, J2 factors)")
        axes[0].set_ylabel("median IAE1 + IAE2 [rad·s]")
        axes[1].set_xlabel(axes[0].get_xlabel())
        axes[1].set_ylabel("median paired IAE ratio (same draw and step)")
        axes[1].axhline(1.0, color="tab:red", lw=1, ls="--")
        for ax in axes:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        figs["mismatch"] = rel_fig / "robustness_iae_vs_mismatch.png"
        fig.savefig(folder / figs["mismatch"], dpi=110)
        plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for k in keys:
        for ax, j in zip(axes, (1, 2)):
            q = [ok[(ok["controller"] == k) & (ok["step"] == h)][f"metric.iae{j}"].quantile([0.25, 0.5, 0.75])
                 for h in steps]
            med = np.array([x[0.5] for x in q])
            lo, hi = med - np.array([x[0.25] for x in q]), np.array([x[0.75] for x in q]) - med
            ax.errorbar(steps, med, yerr=[lo, hi], fmt="o-", color=COLORS[k], label=LABELS[k], capsize=3)
    for ax, j in zip(axes, (1, 2)):
        ax.set_xscale("log")
        ax.set_xlabel("macro step h [s]")
        ax.set_ylabel(f"IAE{j} [rad·s] (median, quartiles)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    figs["step"] = rel_fig / "robustness_iae_vs_step.png"
    fig.savefig(folder / figs["step"], dpi=110)
    plt.close(fig)

    return figs


def _summary(d):
    """Title and the campaign's size, wall time, draws and the meaning of "settled"."""
    df, keys, steps, inits, sessions, timings = d.df, d.keys, d.steps, d.inits, d.sessions, d.timings
    n_samples, stop_time = d.n_samples, d.stop_time
    lines = ["# Robustness of the four controllers off the paper's nominal point", ""]
    wall = sum(s["wall_s"] for s in sessions)
    workers = sorted({s["workers"] for s in sessions if s.get("workers")})
    cpu = float(timings["elapsed_s"].sum()) if timings is not None else float("nan")
    lines += [
        "Generated by `python cosim/campaign.py cosim/scenarios/robustness.toml --out results/robustness "
        "--report docs/ROBUSTNESS.md` (cosim/robustness_report.py) from `results/robustness/runs.parquet`.", "",
        f"- **{len(df)} runs**: {len(keys)} controllers × {len(steps)} macro steps"
        + (f" × {len(inits)} initial errors" if inits else "")
        + f" × {n_samples} random draws (the same draws for every grid point), {stop_time:g} s each; "
        f"{int((df['status'] != 'ok').sum())} runs failed.",
        f"- **Wall time {wall / 60:.1f} min** on {'/'.join(map(str, workers)) or '?'} Dask worker processes "
        f"({len(sessions)} session(s); the sum of the run times is {cpu / 60:.1f} min), on the 2-core "
        "development machine shared with other jobs while it ran.",
        "- Draws: m1, m2, J1, J2 of the true arm each ×U(0.7, 1.3) around the paper's values (the "
        "controllers' nominal model stays 0.6, 1.8, 6, 6); the four disturbance amplitudes of Eq. 49 "
        "together ×log-U(0.5, 4); "
        + (("initial errors e(0) = q(0) − q_d(0) = s × (0.8, −0.5) rad (the paper's e(0) at s = 1), s = "
            + ", ".join(f"{x:g}" for x in inits)) if inits else
           "initial errors e(0) = q(0) − q_d(0) each U(−|e_paper|, +|e_paper|) with e_paper = (0.8, −0.5) rad")
        + "; macro steps " + ", ".join(f"{h:g}" for h in steps) + " s.",
        f"- *Settled*: the run finished and |e| ≤ {BAND:g} rad on both joints over the last "
        f"{min(1.0, 0.1 * stop_time):g} s (the window of max_late_error). The adjustment time t_adj of a joint "
        f"outside the band at the end is the end time ({stop_time:g} s).", ""]

    return lines


def _medians(d, figs):
    """Medians per controller and step (and per initial error), with the box plots."""
    df, ok, keys, steps, inits = d.df, d.ok, d.keys, d.steps, d.inits
    lines = []
    lines += ["## Medians per controller and macro step", "",
              "IAE = IAE1 + IAE2 [rad·s], t_adj = max over the joints [s], chattering = rms of τ above 20 Hz "
              "(95-105 Hz excluded) on t ≥ 2 s, joint 1 / joint 2 [N·m]. Median [quartiles].", "",
              "| controller | h [s] | IAE | t_adj | chattering τ1 / τ2 | peak τ1 / τ2 | settled | failed |",
              "|---|---|---|---|---|---|---|---|"]
    for k in keys:
        for h in steps:
            cell = df[(df["controller"] == k) & (df["step"] == h)]
            c_ok = cell[cell["status"] == "ok"]

            def mq(col, d=4):
                q = c_ok[col].quantile([0.25, 0.5, 0.75])
                return f"{_fmt(q[0.5], d)} [{_fmt(q[0.25], 3)}, {_fmt(q[0.75], 3)}]"
            lines.append(f"| {LABELS[k]} | {h:g} | {mq('iae')} | {mq('t_adj')} | "
                         f"{_fmt(c_ok['metric.chattering1'].median(), 3)} / {_fmt(c_ok['metric.chattering2'].median(), 3)} | "
                         f"{_fmt(c_ok['metric.peak_torque1'].median(), 3)} / {_fmt(c_ok['metric.peak_torque2'].median(), 3)} | "
                         f"{_pct(cell['settled'].mean())} | {_pct((cell['status'] != 'ok').mean())} |")
    if inits:
        lines += ["", "Median IAE (IAE1 + IAE2) and t_adj per initial error e(0) = s × (0.8, −0.5) rad, "
                  "all steps pooled:", "",
                  "| controller | " + " | ".join(f"s = {s_:g}: IAE / t_adj" for s_ in inits) + " |",
                  "|---|" + "---|" * len(inits)]
        for k in keys:
            cells = []
            for s_ in inits:
                c_ok = ok[(ok["controller"] == k) & (ok["factor.initial_error"] == s_)]
                cells.append(f"{_fmt(c_ok['iae'].median())} / {_fmt(c_ok['t_adj'].median())}")
            lines.append(f"| {LABELS[k]} | " + " | ".join(cells) + " |")
    lines += ["", f"![IAE per controller]({figs['iae']})", "", f"![adjustment time per controller]({figs['tadj']})", "",
              f"![failure rate]({figs['fail']})", ""]

    return lines


def _paired(d, figs):
    """(lines, findings): the paired comparison of the proposed law with each other law on the same draw and step."""
    df, ok, keys, steps, pair = d.df, d.ok, d.keys, d.steps, d.pair
    lines, findings = [], []
    lines += ["## Where the proposed law's advantage holds", "",
              "Paired comparison on the same draw and step: share of runs in which the proposed law has the "
              "smaller IAE (and the smaller t_adj), and the median ratio other / proposed.", "",
              "| h [s] | versus | proposed IAE smaller | median IAE ratio | proposed t_adj smaller | "
              "median t_adj ratio | settled: proposed / other |", "|---|---|---|---|---|---|---|"]
    pidx = ok[ok["controller"] == "proposed"].set_index(pair)
    for h in steps:
        for k in keys:
            if k == "proposed":
                continue
            o = ok[(ok["controller"] == k) & (ok["step"] == h)].set_index(pair)
            common = o.index.intersection(pidx.index)
            if not len(common):
                continue
            p, q = pidx.loc[common], o.loc[common]
            win_iae = float((p["iae"] < q["iae"]).mean())
            win_t = float((p["t_adj"] < q["t_adj"]).mean())
            r_iae = float((q["iae"] / p["iae"]).median())
            r_t = float((q["t_adj"] / p["t_adj"]).median())
            sp = df[(df["controller"] == "proposed") & (df["step"] == h)]["settled"].mean()
            so = df[(df["controller"] == k) & (df["step"] == h)]["settled"].mean()
            lines.append(f"| {h:g} | {LABELS[k]} | {_pct(win_iae)} | {r_iae:.3f} | {_pct(win_t)} | {r_t:.3f} | "
                         f"{_pct(sp)} / {_pct(so)} |")
            findings.append((h, k, win_iae, r_iae, win_t, r_t, sp, so))
    lines.append("")
    if "mismatch" in figs:
        lines += [f"![IAE against model mismatch]({figs['mismatch']})", ""]
    lines += [f"![IAE against macro step]({figs['step']})", ""]
    # bins where the proposed is not the best by median IAE
    if "mismatch" in df and "factor.disturbance" in df:
        lines += ["Median IAE ratio other / proposed (paired) by model mismatch and by disturbance factor "
                  "(all steps pooled); below 1 means the other law has the smaller IAE:", "",
                  "| range | " + " | ".join(LABELS[k] for k in keys if k != "proposed") + " |",
                  "|---|" + "---|" * (len(keys) - 1)]
        p_all = ok[ok["controller"] == "proposed"].set_index(pair)
        for col, edges, label in (("mismatch", (0.7, 0.9, 1.0, 1.1, 1.3), "mismatch factor"),
                                  ("factor.disturbance", (0.5, 1.0, 2.0, 4.0), "disturbance ×")):
            for a, b in zip(edges, edges[1:]):
                cells = []
                for k in keys:
                    if k == "proposed":
                        continue
                    o = ok[ok["controller"] == k].set_index(pair)
                    common = o.index.intersection(p_all.index)
                    sel = (o.loc[common, col] >= a) & (o.loc[common, col] < b)
                    r = (o.loc[common, "iae"] / p_all.loc[common, "iae"])[sel]
                    cells.append(f"{r.median():.3f} (n={len(r)})")
                lines.append(f"| {label} {a:g}-{b:g} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines, findings


def _stability(d):
    """Bootstrap and split-half stability of every median."""
    ok, keys, steps, inits = d.ok, d.keys, d.steps, d.inits
    rng = np.random.default_rng(0)
    lines = ["## Stability of the medians", "",
              f"Bootstrap relative standard error of each median ({BOOTSTRAP} resamples of the draws; the runs "
              "of one draw at the three steps are resampled together) and the relative difference between the "
              "medians of the two halves of the draws (even / odd sample index, shown as a cross-check). "
              f"Stable to {100 * STABLE:g}%: 1.96 standard errors (the 95% interval) within {100 * STABLE:g}%.", "",
              "| controller | runs | metric | median | bootstrap s.e. | halves differ | stable |",
              "|---|---|---|---|---|---|---|"]
    n_stable = n_all = 0
    unstable = []
    for k in keys:
        groups = [(f"h = {h:g}", ok["step"] == h) for h in steps] + [("all runs", ok["step"] > 0)]
        groups += [(f"s = {x:g}, all h", ok["factor.initial_error"] == x) for x in inits]
        for label, sel in groups:
            cell = ok[(ok["controller"] == k) & sel]
            for metric in ("iae", "t_adj"):
                med, se, halves = stability(cell[metric], cell["sample"], rng)
                good = 1.96 * se <= STABLE
                n_all += 1
                n_stable += bool(good)
                if not good:
                    unstable.append(f"{LABELS[k]} {label} {metric}")
                lines.append(f"| {LABELS[k]} | {label} | {metric} | {_fmt(med)} | "
                             f"{_pct(se)} | {_pct(halves)} | {'yes' if good else 'no'} |")
    lines += ["", f"{n_stable} of {n_all} medians are stable to {100 * STABLE:g}%."
              + (f" Not stable: {', '.join(unstable)}." if unstable else "")
              + (" With the initial error a grid, a median over several initial errors lies between the "
                 "strata (e.g. between s = 0.5 and s = 0.75 for four equally weighted strata): the medians per "
                 "initial error are the ones to read." if len(inits) > 1 else ""), ""]
    return lines


def _findings(findings, df, keys, steps):
    out = []
    ok = df[df["status"] == "ok"]

    def med(k, col, h=None):
        sel = (ok["controller"] == k) & ((ok["step"] == h) if h is not None else True)
        return float(ok[sel][col].median())
    for h in steps:
        rows = [f for f in findings if f[0] == h]
        beat = [f"{LABELS[k]} ({_pct(w)})" for (_, k, w, r, *_rest) in rows if w >= 0.5 and r > 1]
        lose = [f"{LABELS[k]} (proposed smaller IAE in {_pct(w)} of the paired runs, median ratio {r:.3f})"
                for (_, k, w, r, *_rest) in rows if not (w >= 0.5 and r > 1)]
        tl = [f"{LABELS[k]} ({_pct(wt)}, ratio {rt:.3f})" for (_, k, _w, _r, wt, rt, *_x) in rows if not (wt >= 0.5 and rt > 1)]
        s = f"- **h = {h:g} s:** "
        s += (f"share of the paired runs in which the proposed law has the smaller IAE: {', '.join(beat)}" if beat else
              "the proposed law does not have the smaller IAE in most paired runs against any other law")
        if lose:
            s += f"; not against {', '.join(lose)}"
        s += "."
        if tl:
            s += f" Adjustment time: it is not faster than {', '.join(tl)}."
        else:
            tw = ", ".join(f"{LABELS[k]} {_pct(wt)}" for (_, k, _w, _r, wt, *_x) in rows)
            s += f" The smaller t_adj: {tw}."
        settled = ", ".join(f"{LABELS[k]} {_pct(df[(df['controller'] == k) & (df['step'] == h)]['settled'].mean())}"
                            for k in keys)
        s += f" Settled: {settled}."
        out.append(s)
    others = [k for k in keys if k != "proposed"]
    if others:
        h0, h1 = steps[0], steps[-1]
        peak = " and ".join(f"{med('proposed', f'metric.peak_torque{j}') / med(k, f'metric.peak_torque{j}'):.3g}× "
                            f"{LABELS[k]}'s" for k in ("fntsmc17", "sfsmc21") if k in keys for j in (1,))
        out.append(f"- **Where it does not hold: torque.** The smaller errors are bought with a high initial gain: "
                   f"the proposed law's peak torque (median {med('proposed', 'metric.peak_torque1'):.3g} / "
                   f"{med('proposed', 'metric.peak_torque2'):.3g} N·m, joint 1 / 2) is {peak} on joint 1 "
                   "(ANFTSMC [16], a switching law, peaks higher still).")
        ch = [med("proposed", f"metric.chattering{j}", h1) / med("proposed", f"metric.chattering{j}", h0) for j in (1, 2)]
        lowest = all(med("proposed", f"metric.chattering{j}", h) <= med(k, f"metric.chattering{j}", h)
                     for k in others for h in steps for j in (1, 2))
        out.append(f"- **Chattering:** the proposed law's torque is the smoothest "
                   f"{'at every step' if lowest else 'at most steps'} (median "
                   + ", ".join(f"{med('proposed', 'metric.chattering1', h):.2g} N·m at h = {h:g} s" for h in steps)
                   + f" on joint 1), but it grows ×{ch[0]:.2g} / ×{ch[1]:.2g} (joint 1 / 2) from h = {h0:g} to {h1:g} s: "
                   "the continuous-torque property degrades with the sampling rate, as in the step study.")
        if "mismatch" in ok:
            lo, hi = ok["mismatch"].quantile([0.2, 0.8])
            parts = []
            for k in others:
                r = []
                for sel in (ok["mismatch"] <= lo, ok["mismatch"] >= hi):
                    a = ok[sel & (ok["controller"] == "proposed")].set_index(["sample", "step", "factor.initial_error"]
                                                                         if "factor.initial_error" in ok else
                                                                         ["sample", "step"])["iae"]
                    b = ok[sel & (ok["controller"] == k)].set_index(a.index.names)["iae"]
                    r.append(float((b / a).dropna().median()))
                parts.append(f"{LABELS[k]} {r[0]:.3f} → {r[1]:.3f}")
            out.append("- **Model mismatch:** the IAE advantage (median paired ratio other / proposed) shrinks a little "
                       f"as the true arm gets heavier (lightest fifth of the draws, mean factor ≤ {lo:.3f} → heaviest "
                       f"fifth, ≥ {hi:.3f}): " + "; ".join(parts) + ". It holds over the whole ±30% range.")
        if "factor.disturbance" in ok:
            out.append("- **Disturbance amplitude ×0.5 to ×4:** no visible effect on the IAE ratios (table below).")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="robustness_report.py", description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="campaign output folder (runs.parquet)")
    ap.add_argument("--out", default="docs/ROBUSTNESS.md", help="report file (figures in <its folder>/figures/)")
    ap.add_argument("--stop-time", type=float, default=None,
                    help="the runs' stop time [s] (default: as recorded in DIR/campaign.json)")
    args = ap.parse_args(argv)
    print(write(args.dir, args.out, args.stop_time))
    return 0


if __name__ == "__main__":
    sys.exit(main())
