"""Reliability (4, 6): 500 lifecycles per FMU with bounded memory, fmi2Reset, and property-based driving
with random parameters and inputs. The long and crash-risky loops run in subprocesses (two at a time)."""
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from reliability_driver import ALL_FMUS

WORKER = Path(__file__).with_name("reliability_worker.py")
CYCLES = 500
EXAMPLES = 40
H = 1e-3


def _run_workers(mode, fmus, n, timeout=300):
    def one(name):
        r = subprocess.run([sys.executable, str(WORKER), mode, str(fmus[name]), str(n)],
                           capture_output=True, text=True, timeout=timeout)
        return name, r
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(pool.map(one, ALL_FMUS))
    failures = {name: f"exit {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-6000:]}"
                for name, r in results.items() if r.returncode != 0}
    assert not failures, "\n\n".join(f"{k}: {v}" for k, v in failures.items())
    return {name: json.loads(r.stdout.strip().splitlines()[-1]) for name, r in results.items()}


def test_500_lifecycles_per_fmu_bounded_memory(fmus):
    """instantiate/setup/initialize/step/terminate/free x 500 after a 50-cycle warm-up, in one process per
    FMU: no crash, RSS grows by < 20 MB, sys.path does not grow."""
    report = _run_workers("lifecycle", fmus, CYCLES)
    for name, r in report.items():
        print(f"{name}: {r['cycles']} cycles in {r['seconds']:.2f} s, RSS +{r['rss_growth_mb']:.2f} MB")
        assert r["cycles"] == CYCLES
        assert r["rss_growth_mb"] < 20.0, r
        assert r["sys_path_growth"] == 0, r


def test_property_based_random_parameters_and_inputs(fmus):
    """hypothesis (derandomized, no database): every call returns a status, never fatal or a crash,
    outputs finite whenever the status is OK; invalid parameters/inputs/steps give fmi2Error."""
    report = _run_workers("props", fmus, EXAMPLES)
    for name, r in report.items():
        assert r["examples"] >= EXAMPLES // 2, r


def test_reset_returns_to_start_values(fmus):
    """After changing parameters and stepping, fmi2Reset + initialization with defaults gives the outputs of
    a fresh instance; reset also clears an error. Runs in subprocesses: with pythonfmu 0.7.0, fmi2Reset in a
    process that has used FMU states can segfault a later fmi2ExitInitializationMode (docs/DECISIONS.md,
    "Test isolation")."""
    report = _run_workers("reset", fmus, 5)
    assert sorted(report) == sorted(ALL_FMUS)
