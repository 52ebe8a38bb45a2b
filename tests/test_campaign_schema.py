"""Scenario files: one-line errors naming the key, draws, run enumeration, batching (no FMU runs here)."""
import math
import textwrap

import numpy as np
import pytest

from cosim import campaign as cc
from cosim import study
from fmikit.campaign import shipping
from fmikit.campaign import ScenarioError, load, plan
from fmikit.campaign.runner import Planner, batches

BASE = """
[system]
name = "paper"
[simulation]
step = 1e-3
stop_time = 0.2
[parameters.plant]
m1 = 0.5
q1_start = 0.2
[metrics]
function = "cosim.campaign:campaign_metrics"
[campaign]
seed = 7
samples = 5
grid.system.controller = ["proposed", "sfsmc21"]
grid.simulation.step = [1e-3, 5e-4]
[campaign.draws.plant.m1]
distribution = "uniform"
low = 0.7
high = 1.3
apply = "scale"
[campaign.draws.plant.q1_start]
distribution = "normal"
mean = 0.0
std = 0.1
apply = "offset"
[campaign.factors.disturbance]
targets = ["plant.hf_amplitude1"]
distribution = "log-uniform"
low = 0.5
high = 4.0
"""


@pytest.fixture
def write(tmp_path, fmus):
    def _write(text, name="scenario.toml"):
        p = tmp_path / name
        p.write_text(textwrap.dedent(text))
        return p
    return _write


def _error(path, *overrides):
    with pytest.raises(ScenarioError) as e:
        load(path, cc.SYSTEMS, overrides)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def _base_with_hf(write):
    return write(BASE.replace("q1_start = 0.2", "q1_start = 0.2\nhf_amplitude1 = 0.5"))


@pytest.mark.parametrize("override, expected", [
    ('campaign.draws.plant.m1.low="x"', 'campaign.draws.plant.m1.low: expected a number, got "x"'),
    ("campaign.draws.plant.m1.high=0.5", "campaign.draws.plant.m1.high: must be greater than low (0.7), got 0.5"),
    ('campaign.draws.plant.m1.distribution="beta"', 'campaign.draws.plant.m1.distribution: must be one of'),
    ("campaign.draws.plant.m1.mean=1.0", 'campaign.draws.plant.m1.mean: unknown key for distribution "uniform"'),
    ("campaign.draws.plant.q1_start.std=0", "campaign.draws.plant.q1_start.std: must be > 0, got 0.0"),
    ("campaign.factors.disturbance.low=0", "campaign.factors.disturbance.low: must be > 0 for a log-uniform"),
    ('campaign.draws.plant.m1.apply="times"', "campaign.draws.plant.m1.apply: must be one of"),
    ("campaign.samples=0", "campaign.samples: must be >= 1, got 0"),
    ("campaign.samples=2.5", "campaign.samples: expected an integer, got 2.5"),
    ("campaign.seed=-1", "campaign.seed: must be >= 0, got -1"),
    ("campaign.grid.simulation.step=[1e-3, 3e-3]",
     "campaign.grid.simulation.step[1]: step 0.003 does not divide [0.0, 0.2]"),
    ("campaign.grid.simulation.step=[]", "campaign.grid.simulation.step: expected a non-empty list of values"),
    ("campaign.grid.plant.m2=[1.0, 1.0]", "campaign.grid.plant.m2: values repeat"),
    ('campaign.grid.system.controller=["proposed", "pid"]', "system.controller: unknown controller 'pid'"),
    ("campaign.grid.plant.m1=[0.4, 0.6]",
     "campaign.draws.plant.m1: plant.m1 is already varied by campaign.grid.plant.m1"),
    ("campaign.grid.simulation.stop_time=[1.0]", "campaign.grid.simulation.stop_time: only simulation.step"),
    ("campaign.grid.simulation.step=1e-3", "campaign.grid.simulation.step: expected a non-empty list"),
    ("campaign.bogus=1", "campaign.bogus: unknown key; allowed: seed, samples, paired, grid, draws, factors"),
    ("simulation.step=-1e-3", "simulation.step: must be > 0, got -0.001"),
    ("simulation.stop_time=0.2005", "simulation.step: step 0.001 does not divide [0.0, 0.2005]"),
    ('simulation.ordering="gauss-seidel"', 'simulation.ordering: must be one of "dependencies", "jacobi"'),
    ('simulation.record="plant.q1"', 'simulation.record: expected a non-empty list'),
    ('simulation.record=["q1"]', "simulation.record[0]: expected 'instance.variable', got \"q1\""),
    ('metrics.function="cosim.campaign"', "metrics.function: expected 'module:function'"),
    ('system.name="robot"', 'system.name: unknown system "robot"; known: "paper"'),
    ("system.speed=3", 'system.speed: unknown option of system "paper"'),
    ("parameters.arm.m1=1.0", 'parameters.arm: unknown instance; system "paper" has plant, reference, controller'),
    ("parameters.plant.m1=[1, 2]", "parameters.plant.m1: expected a number, true/false or a string, got [1, 2]"),
    ("campaign.draws.plant.q1_start.apply=\"scale\"", None),
    ('campaign.factors.disturbance.targets=["plant.hf_amplitude2"]',
     'campaign.factors.disturbance.apply: "scale" needs a base value parameters.plant.hf_amplitude2'),
    ("campaign.factors.disturbance.coefficients=[2.0]",
     'campaign.factors.disturbance.coefficients: coefficients apply to "value" (c x) and "offset"'),
    ('campaign.factors.disturbance.apply="offset"', None),
    ('campaign.factors.disturbance.coefficients=[1, 2]',
     "campaign.factors.disturbance.coefficients: expected a list of 1 numbers (one per target), got [1, 2]"),
    ('campaign.draws.arm.m1={distribution="uniform", low=1, high=2}',
     'campaign.draws.arm.m1: unknown instance "arm"; system "paper" has plant, reference, controller'),
])
def test_one_line_error_naming_the_key(write, override, expected):
    p = _base_with_hf(write)
    if expected is None:                       # a valid variation of the base: no error
        load(p, cc.SYSTEMS, [override])
        return
    msg = _error(p, override)
    assert msg.startswith(f"{p}: "), msg
    assert expected in msg, msg


def test_a_campaign_without_its_extra_is_one_line_naming_what_is_missing(tmp_path, monkeypatch, capsys):
    """The study installs without the campaign extra: the CLI says so before it builds or writes anything."""
    from fmikit.campaign import runner
    monkeypatch.setattr(runner, "CAMPAIGN_MODULES", ("pyarrow", "fmikit_no_such_module", "pandas"))
    (tmp_path / "scenario.toml").write_text(textwrap.dedent(BASE))
    assert cc.main([str(tmp_path / "scenario.toml"), "--out", str(tmp_path / "out"), "--no-progress"]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        "campaign.py: error: a campaign needs fmikit's campaign extra; not installed: fmikit_no_such_module "
        '(pip install "fmikit[campaign]", or "./toolkit[campaign]" from a clone)']
    assert not (tmp_path / "out").exists()


def test_missing_sections_and_toml_errors(write):
    assert "system: missing" in _error(write("[simulation]\nstep = 1e-3\nstop_time = 1.0\n"))
    assert "not valid TOML" in _error(write("[system\n"))
    p = write("""
    [system]
    fmus = { plant = "nowhere/RobotArmPlant.fmu" }
    [simulation]
    step = 1e-3
    stop_time = 1.0
    """)
    assert "system.fmus.plant: FMU file" in _error(p) and "does not exist" in _error(p)
    p = write(BASE.replace("apply = \"scale\"", "apply = \"scale\"\nwidth = 2", 1))
    assert "campaign.draws.plant.m1.width: unknown key" in _error(p)
    p = write(BASE.replace("[campaign.draws.plant.m1]\ndistribution = \"uniform\"\n", "[campaign.draws.plant.m1]\n"))
    assert "campaign.draws.plant.m1.distribution: missing" in _error(p)
    p = write(BASE.replace('targets = ["plant.hf_amplitude1"]\n', ""))
    assert "campaign.factors.disturbance.targets: missing" in _error(p)


def test_bare_system_name_is_the_named_system(write):
    sc = load(write('system = "paper"\n[simulation]\nstep = 1e-3\nstop_time = 0.1\n'), cc.SYSTEMS)
    assert sc.system_name == "paper" and sc.system_options == {}


def test_explicit_fmus_connected_by_name_is_the_study_loop(write, fmus):
    p = write(f"""
    [system]
    fmus.plant = "{fmus['RobotArmPlant']}"
    fmus.reference = "{fmus['ReferenceTrajectory']}"
    fmus.controller = "{fmus['ProposedANFTSMC']}"
    connect = "by-name"
    [simulation]
    step = 1e-3
    stop_time = 0.1
    """)
    sc = load(p)
    assert set(sc.connections) == set(study.CONNECTIONS)
    p = write(f"""
    [system]
    fmus = {{ plant = "{fmus['RobotArmPlant']}" }}
    connect = "by-name"
    [simulation]
    step = 1e-3
    stop_time = 0.1
    """)
    assert "system.connect: input plant.tau1: no other instance has an output named 'tau1'" in _error(p)


def test_draws_depend_on_seed_and_sample_only(write):
    sc = load(_base_with_hf(write), cc.SYSTEMS)
    forward = [sc.draw(s) for s in range(sc.samples)]
    backward = [sc.draw(s) for s in reversed(range(sc.samples))][::-1]
    assert [[v for _, v in d] for d in forward] == [[v for _, v in d] for d in backward]
    # the same numbers as numpy's SeedSequence spawned per sample, in declaration order
    for s, d in enumerate(forward):
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(7).spawn(s + 1)[s]))
        expect = [rng.uniform(0.7, 1.3), rng.normal(0.0, 0.1), math.exp(rng.uniform(math.log(0.5), math.log(4.0)))]
        assert [v for _, v in d] == expect
    assert len({d[0][1] for d in forward}) == sc.samples          # samples differ
    other = load(_base_with_hf(write), cc.SYSTEMS, ["campaign.seed=8"])
    assert other.draw(0)[0][1] != forward[0][0][1]


def test_plan_applies_scale_offset_factor_and_grid(write):
    sc = load(_base_with_hf(write), cc.SYSTEMS)
    common, runs = plan(sc, cc.SYSTEMS)
    assert len(runs) == sc.n_runs == 2 * 2 * 5
    assert [r["run"] for r in runs] == list(range(20))
    for r in runs:
        d = {v.key: x for v, x in sc.draw(r["sample"])}
        p = r["parameters"]["plant"]
        assert p["m1"] == 0.5 * d["plant.m1"] and p["q1_start"] == 0.2 + d["plant.q1_start"]
        assert p["hf_amplitude1"] == 0.5 * d["disturbance"]
        assert r["columns"]["param.plant.m1"] == p["m1"] and r["columns"]["factor.disturbance"] == d["disturbance"]
        g = sc.grid_point(r["grid"])
        assert r["step"] == g[1][1] and r["columns"]["system.controller"] == g[0][1]
        # FMUs by content hash: the name and the client's path of each hash travel in common
        digest = r["fmus"]["controller"]
        assert common["files"][digest] == f"{study.CONTROLLER_FMUS[g[0][1]]}.fmu"
        assert shipping.file_hash(common["sources"][digest]) == digest == r["columns"]["fmu.controller"]
        assert r["timeout_s"] == 60.0 + 1e-3 * round(sc.stop_time / r["step"])
    # paired: every grid point sees the same draws; runs are sample-major
    assert {r["columns"]["param.plant.m1"] for r in runs if r["sample"] == 3} == {runs[12]["columns"]["param.plant.m1"]}
    assert [r["grid"] for r in runs[:4]] == [0, 1, 2, 3]


def test_factor_coefficients_move_along_a_direction(write):
    p = write(BASE.replace("[campaign.factors.disturbance]", """[campaign.factors.initial_error]
targets = ["plant.q1_start", "plant.m1"]
coefficients = [0.8, -0.1]
apply = "offset"
values = [0.5, 1.0]

[campaign.factors.disturbance]""").replace("q1_start = 0.2", "q1_start = 0.2\nhf_amplitude1 = 0.5")
                .replace("[campaign.draws.plant.m1]\ndistribution = \"uniform\"\nlow = 0.7\nhigh = 1.3\napply = \"scale\"\n", "")
                .replace("[campaign.draws.plant.q1_start]\ndistribution = \"normal\"\nmean = 0.0\nstd = 0.1\napply = \"offset\"\n", ""))
    sc = load(p, cc.SYSTEMS)
    _, runs = plan(sc, cc.SYSTEMS)
    for r in runs:
        s = r["columns"]["factor.initial_error"]
        assert r["parameters"]["plant"]["q1_start"] == 0.2 + 0.8 * s and r["parameters"]["plant"]["m1"] == 0.5 - 0.1 * s


def test_more_samples_extend_the_same_campaign(write):
    p = _base_with_hf(write)
    small, big = load(p, cc.SYSTEMS), load(p, cc.SYSTEMS, ["campaign.samples=9"])
    assert small.fingerprint == big.fingerprint
    _, a = plan(small, cc.SYSTEMS)
    _, b = plan(big, cc.SYSTEMS)
    assert [r["columns"] for r in a] == [r["columns"] for r in b[:len(a)]]
    assert load(p, cc.SYSTEMS, ["campaign.seed=1"]).fingerprint != small.fingerprint


def _rule_order(runs, done=()):
    """The handing-out order, as a sort of every pending run's dict: waves of a quarter of the samples
    (of the highest pending sample), the longest runs (smallest step) first within a wave, then by index."""
    pending = [r for r in runs if r["run"] not in done]
    wave = math.ceil((max(r["sample"] for r in pending) + 1) / 4)
    return [r["run"] for r in sorted(pending, key=lambda r: (r["sample"] // wave, -1.0 / r["step"]))]


def test_guided_batches_cover_every_run_once_longest_first(write):
    sc = load(_base_with_hf(write), cc.SYSTEMS, ["campaign.samples=50"])
    _, runs = plan(sc, cc.SYSTEMS)
    bs = batches(Planner(sc, cc.SYSTEMS), n_workers=2)
    flat = [r["run"] for b in bs for r in b]
    assert sorted(flat) == list(range(len(runs)))
    assert flat == _rule_order(runs)
    sizes = [len(b) for b in bs]
    assert sizes == sorted(sizes, reverse=True) and sizes[0] == math.ceil(len(runs) / 8) and sizes[-1] == 1
    order = [r for b in bs for r in b]
    waves = [r["sample"] // 13 for r in order]           # 50 samples: waves of ceil(50 / 4) = 13
    assert waves == sorted(waves)
    for w in set(waves):
        steps = [r["step"] for r in order if r["sample"] // 13 == w]
        assert steps == sorted(steps)      # within a wave: smallest step (longest run) first
    assert [len(b) for b in batches(Planner(sc, cc.SYSTEMS), 2, batch_size=7)][:-1] == [7] * (len(runs) // 7)


@pytest.mark.parametrize("grid", [
    # the step axis first, then two more (its stride in the grid index is 6), and steps out of order
    'grid.simulation.step = [5e-4, 1e-3, 2.5e-4]\ngrid.system.controller = ["proposed", "sfsmc21"]\n'
    'grid.plant.max_step = [1e-4, 5e-5, 2e-5]',
    # no step axis: one class
    'grid.system.controller = ["proposed", "sfsmc21"]',
])
def test_run_order_is_the_sort_rule_without_a_list_of_runs(write, grid):
    """The lazy order (mixed-radix grid indices, a bitmap of finished runs) equals the sort of every pending
    run, with and without finished runs (a resumed campaign: the wave follows the highest pending sample)."""
    from fmikit.campaign.runner import RunOrder
    from fmikit.campaign.store import RunSet
    text = BASE.replace("q1_start = 0.2", "q1_start = 0.2\nhf_amplitude1 = 0.5").replace('grid.system.controller = ["proposed", "sfsmc21"]\ngrid.simulation.step = [1e-3, 5e-4]', grid)
    sc = load(write(text.replace("samples = 5", "samples = 23")), cc.SYSTEMS)
    _, runs = plan(sc, cc.SYSTEMS)
    planner = Planner(sc, cc.SYSTEMS)
    rng = np.random.default_rng(1)
    reached = 0
    for done in (set(), set(rng.choice(len(runs), len(runs) // 3, replace=False).tolist()),
                 set(range(len(runs))) - {3, len(runs) // 2}):
        rs = RunSet(len(runs))
        rs.update(sorted(done))
        assert len(rs) == len(done) and all((r in rs) == (r in done) for r in range(len(runs)))
        order = RunOrder(planner, rs)
        got = [r for r, _, _ in order.take(len(runs) + 5)]
        assert got == _rule_order(runs, done) and order.left == 0 and order.peek() is None
        reached += len(got)
    assert reached > len(runs)
