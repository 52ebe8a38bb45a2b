"""Robustness campaigns of the paper's loop: ``python cosim/campaign.py SCENARIO --out DIR [options]``.

Runs a scenario file (TOML; schema in docs/CAMPAIGNS.md) on a local Dask cluster (worker processes =
cores, loopback only), on an existing Dask scheduler (``--scheduler tcp://host:8786``, or ``tls://`` with
``--tls-ca-file/--tls-cert/--tls-key``) or on workers started over SSH (``--ssh HOST1,HOST2``), showing
progress on stderr, and writes DIR/runs.parquet (one row per run: FMU hashes, parameters, status, message,
metrics), DIR/timings.parquet and, when asked for, DIR/trajectories.parquet. Interrupted (Ctrl-C, a lost
client), the same command resumes: finished runs are skipped (timed-out ones too, unless
``--retry-timeouts``).

This module also gives the study's names to the generic engine (fmikit.campaign): the system
``name = "paper"`` (options ``controller`` = proposed | anftsmc16 | fntsmc17 | sfsmc21, ``fmu_dir`` and
``native``: the native FMUs of ``<fmu_dir>/native/``, by default when they exist) is the loop of
cosim/study.py, and ``cosim.campaign:campaign_metrics`` its metrics per run (IAE, ISV, adjustment time,
peak torque, chattering, max late error per joint, from cosim.study.study_metrics).

``--report FILE.md`` writes the robustness report (cosim/robustness_report.py) of the table, figures in
``<FILE's folder>/figures/``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from cosim import build, native_build, robustness_report, study
from cosim.fmu_specs import SPECS
from fmikit.campaign import (CampaignError, OptionError, ScenarioError, SystemSpec, Tls, load, require_campaign_extra,
                            run_campaign)

#: the recorded variables the metrics need (plant state, reference position, torque)
PAPER_RECORD = ("plant.q1", "plant.q2", "reference.qd1", "reference.qd2", "controller.tau1", "controller.tau2")
PAPER_OPTIONS = ("controller", "fmu_dir", "native")
METRIC_NAMES = ("iae", "isv", "t_adj", "peak_torque", "chattering", "max_late_error")


def paper_system(options, base_dir) -> SystemSpec:
    """System provider of ``system.name = "paper"``: plant, reference and one controller, as cosim.study."""
    for k in options:
        if k not in PAPER_OPTIONS:
            raise OptionError(k, f"unknown option of system \"paper\"; allowed: {', '.join(PAPER_OPTIONS)}")
    key = options.get("controller", "proposed")
    if key not in study.CONTROLLER_FMUS:
        raise OptionError("controller", f"unknown controller {key!r}; known: {', '.join(study.CONTROLLER_FMUS)}")
    fmu_dir = options.get("fmu_dir")
    if fmu_dir is not None and not isinstance(fmu_dir, str):
        raise OptionError("fmu_dir", f"expected a folder name, got {fmu_dir!r}")
    d = (Path(base_dir) / fmu_dir).resolve() if fmu_dir else study.FMU_DIR
    native = options.get("native")
    if native is not None and not isinstance(native, bool):
        raise OptionError("native", f"expected true or false, got {native!r}")
    if native is None:
        native = uses_native(d)
    if native:
        d = native_build.native_dir(d)
    paths = study.fmu_paths(key, d)
    for inst, p in paths.items():
        if not p.is_file():
            how = "python cosim/build.py --native" if native else "python cosim/build.py"
            raise OptionError("native" if native else "fmu_dir" if fmu_dir else "controller",
                              f"FMU {p} of instance {inst} does not exist (build it: {how})")
    return SystemSpec({k: str(v) for k, v in paths.items()}, tuple(study.CONNECTIONS), PAPER_RECORD)


SYSTEMS = {"paper": paper_system}


def campaign_metrics(result, run):
    """Metrics of one run, per joint: {"iae1", "iae2", "isv1", ..., "max_late_error2"} (cosim.study)."""
    data = {"time": result.time, **{n.split(".", 1)[1]: result[n] for n in result.names}}
    options = run.get("options") or {}
    m = study.study_metrics(data, options.get("chattering_from", study.CHATTERING_FROM))
    return {f"{name}{j + 1}": m[name][j] for name in METRIC_NAMES for j in range(2)}


def uses_native(fmu_dir) -> bool:
    """The default of option ``native``: whether the native twins of every FMU of the study are in fmu_dir/native."""
    native = native_build.native_dir(fmu_dir)
    return all((native / f"{name}.fmu").is_file() for name in SPECS)


def _needs_build(sc):
    return sc.system_name == "paper" and "fmu_dir" not in sc.system_options


def _build(sc):
    """Refresh the FMUs of the study that the scenario uses (Python, or native when it uses those)."""
    native = sc.system_options.get("native")
    if native is None:
        native = uses_native(study.FMU_DIR)
    build.build(quiet=True)
    if native:
        native_build.build(quiet=True)


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="campaign.py", description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[2:]))
    ap.add_argument("scenario", help="scenario file (TOML)")
    ap.add_argument("--out", required=True, help="output folder (runs.parquet, parts/, ...)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="address of a running Dask scheduler, tcp://HOST:PORT or tls://HOST:PORT "
                         "(default: a local cluster on the loopback interface)")
    ap.add_argument("--tls-ca-file", default=None, metavar="PEM", help="TLS: the cluster's CA certificate")
    ap.add_argument("--tls-cert", default=None, metavar="PEM", help="TLS: this client's certificate (signed by the CA)")
    ap.add_argument("--tls-key", default=None, metavar="PEM", help="TLS: its private key (if not in --tls-cert)")
    ap.add_argument("--ssh", default=None, metavar="HOST1,HOST2",
                    help="start a scheduler on HOST1 and --workers worker processes (default 1) on each host over SSH")
    ap.add_argument("--ssh-port", type=int, default=None, help="SSH port of the hosts (default 22)")
    ap.add_argument("--ssh-user", default=None, help="SSH user name (default: yours)")
    ap.add_argument("--ssh-key", default=None, metavar="FILE", help="SSH private key (default: your SSH agent and keys)")
    ap.add_argument("--ssh-known-hosts", default=None, metavar="FILE",
                    help="known_hosts file to check the hosts' keys against (default ~/.ssh/known_hosts)")
    ap.add_argument("--remote-python", default=None, metavar="PATH",
                    help="Python on the SSH hosts (default: this interpreter's path)")
    ap.add_argument("--jobqueue", default=None, choices=("slurm", "pbs"),
                    help="submit the workers as jobs of a batch scheduler (dask-jobqueue; docs/CAMPAIGNS.md)")
    ap.add_argument("--jobs", type=int, default=1, help="with --jobqueue: jobs to submit (default 1)")
    ap.add_argument("--job-option", action="append", default=[], metavar="KEY=VALUE",
                    help="with --jobqueue: cores, memory, walltime, queue, account, python, interface, prologue "
                         "(a shell line, repeatable), directive (a scheduler directive, repeatable)")
    ap.add_argument("--workers", type=int, default=None,
                    help="local worker processes (default: cores); with --scheduler: wait for this many workers; "
                         "with --ssh: worker processes per host")
    ap.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                    help="time limit of each run (simulation.timeout_s; default: 60 s + 1 ms per macro step)")
    ap.add_argument("--retry-timeouts", action="store_true", help="run again the runs that timed out before")
    ap.add_argument("--batch-size", type=int, default=None,
                    help="runs per Dask task (default: guided, shrinking from 1/(4 x workers) of the runs left)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scenario key, e.g. --set simulation.stop_time=0.5 --set campaign.samples=8")
    ap.add_argument("--restart", action="store_true", help="discard the results in --out and start over")
    ap.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    ap.add_argument("--report", default=None, metavar="FILE.md",
                    help="write the robustness report (Markdown; figures in <folder of FILE>/figures/)")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    if args.batch_size is not None and args.batch_size < 1:
        ap.error(f"--batch-size must be >= 1, got {args.batch_size}")
    if args.timeout is not None and not args.timeout > 0:
        ap.error(f"--timeout must be > 0, got {args.timeout}")
    if sum(map(bool, (args.ssh, args.scheduler, args.jobqueue))) > 1:
        ap.error("give one of --ssh, --scheduler and --jobqueue")
    if args.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {args.jobs}")
    try:
        args.job_options = job_options(args.job_option)
    except ValueError as e:
        ap.error(str(e))
    tls = (args.tls_ca_file, args.tls_cert)
    if any(tls) and not all(tls):
        ap.error("TLS needs both --tls-ca-file and --tls-cert")
    return args


JOB_OPTIONS = {"cores": int, "memory": str, "walltime": str, "queue": str, "account": str, "python": str,
               "interface": str, "prologue": list, "directive": list}


def job_options(items):
    """--job-option KEY=VALUE items -> keyword arguments of fmikit.campaign.batch.batch_cluster."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in JOB_OPTIONS:
            raise ValueError(f"--job-option {item!r}: expected KEY=VALUE with KEY one of {', '.join(JOB_OPTIONS)}")
        kind = JOB_OPTIONS[key]
        if kind is list:
            out.setdefault("job_directives" if key == "directive" else "prologue", []).append(value)
        elif kind is int:
            if not value.isdigit() or int(value) < 1:
                raise ValueError(f"--job-option {item!r}: {key} must be a whole number >= 1")
            out[key] = int(value)
        else:
            out[key] = value
    return out


def _tls(args):
    return Tls(args.tls_ca_file, args.tls_cert, args.tls_key) if args.tls_ca_file else None


def _ssh_options(args):
    """asyncssh's connect options of the command line."""
    options = {}
    if args.ssh_port:
        options["port"] = args.ssh_port
    if args.ssh_user:
        options["username"] = args.ssh_user
    if args.ssh_key:
        options["client_keys"] = [args.ssh_key]
    if args.ssh_known_hosts:
        options["known_hosts"] = args.ssh_known_hosts
    return options


def main(argv=None):
    args = parse_args(argv)
    try:
        require_campaign_extra()                # before a build that a missing extra would waste
        overrides = list(args.set) + ([f"simulation.timeout_s={args.timeout!r}"] if args.timeout else [])
        sc = load(args.scenario, SYSTEMS, overrides)
        if _needs_build(sc):
            _build(sc)
        ssh = [h.strip() for h in args.ssh.split(",") if h.strip()] if args.ssh else None
        summary = run_campaign(sc, args.out, SYSTEMS, scheduler=args.scheduler, workers=args.workers,
                               batch_size=args.batch_size, restart=args.restart, progress=not args.no_progress,
                               tls=_tls(args), ssh=ssh, ssh_options=_ssh_options(args),
                               remote_python=args.remote_python, retry_timeouts=args.retry_timeouts,
                               jobqueue=(args.jobqueue, args.jobs, args.job_options) if args.jobqueue else None)
        print(f"campaign: {summary['runs']} runs ({summary['skipped']} finished before, {summary['ran']} run now"
              + (f" on {summary['workers']} workers at {summary['scheduler']}" if summary["workers"] else "")
              + f", {summary['wall_s']:.1f} s), {summary['failed']} failed"
              + (f" ({summary['timeout']} timed out)" if summary.get("timeout") else "") + f" -> {summary['path']}")
        if summary["missing"]:
            print(f"campaign: error: runs missing from the table: {summary['missing'][:10]}", file=sys.stderr)
            return 1
        if args.report:
            robustness_report.write(args.out, args.report, sc.stop_time)
            print(f"campaign: report {args.report}")
        return 0
    except KeyboardInterrupt:
        print(f"campaign.py: interrupted; finished runs are kept in {args.out}/parts: run the same command "
              "again to resume", file=sys.stderr)
        return 130
    except (ScenarioError, CampaignError) as e:
        if args.debug:
            raise
        print(f"campaign.py: error: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # noqa: BLE001 - one line, no traceback (--debug shows it)
        if args.debug:
            raise
        print(f"campaign.py: error: {type(e).__name__}: {' '.join(str(e).split())} (--debug shows the traceback)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
