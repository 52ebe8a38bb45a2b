"""Workers and their supervisor: every check runs in a worker process with a time limit, so that an FMU
that crashes or never returns costs one finding, not the host.

A worker (``python -m fmikit.conformance --worker FMU --checks ... --module M``) opens the FMU once and runs
the checks of module ``M`` (its ``FUNCTIONS``), printing one JSON line per event: ``started``, ``probe`` (a
:meth:`Library.beyond` block begins or ends), the ``check``'s result. A watchdog thread ends the worker
when a check outlives its time limit, after printing which FMU call was in progress (``hung``). The
supervisor (:func:`run_checks`) reads the lines as they come, kills the worker's whole process group when a
check outlives its limit (by a grace period: the watchdog may not get to run) or when the watchdog
reported, and resumes the remaining checks in a new worker. A crash or a hang inside a ``beyond`` block is
advice on its house rule; elsewhere it fails the check.
"""
from __future__ import annotations

import importlib
import json
import os
import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time

from .. import binding
from .archive import Malformed
from .result import Result
from .rules import Advice, Failure, FatalStatus, Findings, NotChecked, clause

#: time limit of one check (s), unless the options give one ("time_limit")
TIME_LIMIT_S = 120.0
#: the supervisor's extra wait beyond a check's limit before it kills the worker itself
GRACE_S = 10.0
#: a worker's limit to open the FMU (extraction, loading the binary) and between checks
STARTUP_LIMIT_S = 120.0

_OUT = threading.Lock()


def emit(record):
    with _OUT:
        sys.stdout.write(json.dumps(record) + "\n")
        sys.stdout.flush()


def time_limit(options, check):
    return float(options.get("time_limit") or TIME_LIMIT_S)


def _format_call(call):
    if not call:
        return "the check's own code (no FMU call was in progress)"
    name, args = call
    return f"{name}({', '.join(map(str, args))})"


class _Watchdog(threading.Thread):
    """Ends the worker when the check outlives ``limit``, after reporting the FMU call in progress."""

    def __init__(self, lib, check, limit):
        super().__init__(daemon=True)
        self.lib, self.check, self.limit = lib, check, limit
        self.done = threading.Event()
        self.start()

    def run(self):
        if not self.done.wait(self.limit):
            lib, probes = self.lib, self.lib._probes
            emit({"hung": self.check, "call": _format_call(lib.call), "probe": probes[-1] if probes else None,
                  "limit": self.limit, "advice": [list(a) for a in lib.findings.advice],
                  "failures": [[lib.clause(c), m] for c, m in lib.findings.failures]})
            os._exit(75)


def _run_one(lib, fn, options):
    """(summary, not_checked, replace the worker) of one check function; its findings in lib.findings."""
    summary, not_checked, replace = "", None, False
    try:
        summary = fn(lib, options) or ""
    except NotChecked as e:
        not_checked = str(e)
    except Failure as e:
        lib.findings.fail(e.clause, str(e))
    except Advice as e:
        lib.findings.advise(e.rule, str(e))
    except FatalStatus as e:
        if not e.args[1:]:
            lib.findings.fail("status", str(e))
        replace = True
    except Exception as e:  # noqa: BLE001 - a check that cannot complete is reported, never a traceback
        lib.findings.fail("status", f"the check could not complete: {type(e).__name__}: {e}")
    return summary, not_checked, replace or lib.fatal


def worker(fmu, checks, options, module):
    """Run ``checks`` of ``module`` on ``fmu`` in this process, one JSON line per event on stdout."""
    from .library import Library
    mod = importlib.import_module(module)
    try:
        lib = Library(fmu, emit=emit, interface=getattr(mod, "INTERFACE", binding.CO_SIMULATION))
    except Malformed as e:
        emit({"malformed": e.line, "clause": clause(e.clause, e.version)})
        return
    except NotChecked as e:
        emit({"not_checked": str(e)})
        return
    titles = getattr(mod, "TITLES", {})
    lib.judging = True
    for name in checks:
        emit({"started": name})
        lib.findings = Findings()
        t0 = time.perf_counter()
        dog = _Watchdog(lib, name, time_limit(options, name))
        try:
            summary, not_checked, replace = _run_one(lib, mod.FUNCTIONS[name], options)
        finally:
            dog.done.set()
        f = lib.findings
        emit({"check": name, "title": lib.name(titles[name]) if name in titles else name, "summary": summary,
              "failures": [[lib.clause(c), m] for c, m in f.failures], "advice": [list(a) for a in f.advice],
              "not_checked": not_checked, "more": f.more(), "seconds": time.perf_counter() - t0})
        del lib.messages[:]
        if replace:
            emit({"replace": True})
            return
    emit({"done": True})


# ------------------------------------------------------------------------------------------------------
# supervisor

def _kill_group(p):
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _start(fmu, checks, options, module, err):
    cmd = [sys.executable, "-m", "fmikit.conformance", "--worker", str(fmu), "--checks", ",".join(checks),
           "--options", json.dumps(options), "--module", module]
    # a session of its own: the supervisor can kill the worker and anything it started, all at once
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=err, text=True,
                            start_new_session=True)


def _read(p, options):
    """The worker's records, read as they come, and how it ended: (records, ("hung", record) or
    ("timeout", check, probe) or None)."""
    lines = queue.Queue()

    def reader():
        for line in p.stdout:
            lines.put(line)
        lines.put(None)
    threading.Thread(target=reader, daemon=True).start()
    records, started, probe = [], None, None
    deadline = time.monotonic() + STARTUP_LIMIT_S
    while True:
        try:
            line = lines.get(timeout=max(0.05, deadline - time.monotonic()))
        except queue.Empty:
            _kill_group(p)
            return records, ("timeout", started, probe)
        if line is None:
            return records, None
        try:
            rec = json.loads(line)
        except ValueError:
            continue
        if not isinstance(rec, dict):
            continue
        records.append(rec)
        if "hung" in rec:
            _kill_group(p)
            return records, ("hung", rec)
        if "started" in rec:
            started, probe = rec["started"], None
            deadline = time.monotonic() + time_limit(options, started) + GRACE_S
        elif "probe" in rec:
            probe = rec["probe"]
        elif "check" in rec:
            started, probe = None, None
            deadline = time.monotonic() + STARTUP_LIMIT_S


def _last_line(stderr):
    """The last line the worker printed on stderr (the FMU's or the interpreter's last word), shortened."""
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    return (lines[-1][:300] if lines else "(nothing on stderr)")


def _how(code):
    if code is None:
        return "did not end"
    return f"was killed by signal {-code}" if code < 0 else f"exited with code {code}"


def _lost(fmu, check, probe, text, version, clause_key, level):
    """The result of a check whose worker crashed or hung in it."""
    if probe:
        return Result(fmu, check, advice=[(probe, text)], level=level)
    return Result(fmu, check, failures=[(clause(clause_key, version), text)], level=level)


def run_checks(fmu, checks, options, module, version, clauses=None, level="standard"):
    """Results of ``checks`` (of ``module``) on ``fmu``, each worker replaced when it dies or hangs."""
    results, pending, clauses = [], list(checks), clauses or {}
    while pending:
        with tempfile.TemporaryFile(mode="w+") as err:
            p = _start(fmu, pending, options, module, err)
            records, ended = _read(p, options)
            code = p.wait()
            _kill_group(p)                     # what the worker left in its session
            err.seek(0)
            tail = _last_line(err.read())
        done = replace = False
        started = None
        for rec in records:
            if "malformed" in rec:
                return [Result(fmu, "open", failures=[(rec["clause"], rec["malformed"])], level=level)]
            if "not_checked" in rec and "check" not in rec:
                return results + [Result(fmu, c, not_checked=rec["not_checked"], level=level) for c in pending]
            if "started" in rec:
                started = rec["started"]
            elif "check" in rec:
                results.append(Result.from_dict(rec, fmu, level))
                pending.remove(rec["check"])
                started = None
            done = done or bool(rec.get("done"))
            replace = replace or bool(rec.get("replace"))
        if done:
            if code != 0:
                results.append(Result(fmu, "host-exit", failures=[(clause("instantiate", version),
                               f"the worker {_how(code)} after completing its checks: {tail}")], level=level))
            break
        if replace:
            continue
        if ended and ended[0] == "hung":
            rec = ended[1]
            text = (f"{rec['call']} did not return within {rec['limit']:g} s: the worker was stopped and the "
                    "other checks go on")
            lost = _lost(fmu, rec["hung"], rec.get("probe"), text, version, clauses.get(rec["hung"], "status"), level)
            # what the check had found before the call that did not return
            lost.advice = [tuple(a) for a in rec.get("advice", ())] + lost.advice
            lost.failures = [tuple(f) for f in rec.get("failures", ())] + lost.failures
            results.append(lost)
            pending.remove(rec["hung"])
            continue
        if ended and ended[0] == "timeout" and ended[1]:
            _, check, probe = ended
            text = (f"the check did not end within {time_limit(options, check) + GRACE_S:g} s (the FMU call in "
                    "progress could not be named): the worker was stopped and the other checks go on")
            results.append(_lost(fmu, check, probe, text, version, clauses.get(check, "status"), level))
            pending.remove(check)
            continue
        if started is None:
            why = "did not start in time" if ended else _how(code)
            results += [Result(fmu, c, failures=[(clause("status", version), f"the worker {why} before the check "
                                                                            f"started: {tail}")], level=level)
                        for c in pending]
            break
        probe = next((r["probe"] for r in reversed(records) if "probe" in r), None)
        text = f"the host process {_how(code)} during this check: {tail}"
        results.append(_lost(fmu, started, probe, text, version, clauses.get(started, "status"), level))
        pending.remove(started)
    return results
