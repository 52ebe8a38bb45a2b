"""Scenario files (TOML): schema, validation and the enumeration of a campaign's runs.

A scenario names a system, an experiment, base parameter values, a metrics function and a campaign
(grids and random draws). Every mistake is reported as one :class:`ScenarioError` line naming the file and
the key, e.g. ``scenario.toml: campaign.draws.plant.m1.low: expected a number, got "x"``.
The schema is documented in docs/CAMPAIGNS.md; :data:`SCHEMA_DOC` below is its short form.
"""
from __future__ import annotations

import hashlib
import json
import math
try:
    import tomllib
except ModuleNotFoundError:   # Python 3.10: the same parser as the tomli package
    import tomli as tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

SCHEMA_DOC = """\
[system]        name = "NAME" plus provider options (a system provider registered by the tool; a bare
                system = "NAME" at the top level is the same without options), or
                fmus = {inst = "path.fmu"} (relative to the scenario file) with
                connections = [["a.out", "b.in"], ...] or connect = "by-name"
[simulation]    step (s), stop_time (s), start_time = 0, ordering = "dependencies"|"jacobi",
                record = ["inst.var", ...] (default: the provider's list, else every Real output),
                record_every = 1, timeout_s = seconds per run (default: 60 s + 1 ms per macro step)
[parameters.INST]  NAME = value            base values {instance: {name: value}}
[metrics]       function = "module:function"  (called as f(result, run) -> {name: number}), options = {}
[trajectories]  every = seconds, variables = ["inst.var", ...]   (optional, decimated, per run)
[campaign]      seed = int, samples = number of random draws per grid point (default 1),
                paired = true (every grid point sees the same draws: draw k depends on seed and k only)
[campaign.grid]     INST.NAME = [values], simulation.step = [values], system.OPTION = [values]
[campaign.draws.INST.NAME]  distribution = "uniform" (low, high) | "normal" (mean, std) |
                            "log-uniform" (low, high > 0); apply = "value" | "scale" | "offset"
[campaign.factors.NAME]     targets = ["inst.name", ...], apply = "scale" | "offset" | "value",
                            coefficients = [c, ...] (per target, offset/value: base + c x, c x),
                            and either values = [...] (a grid) or a distribution as for draws
"""

DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "log-uniform": ("low", "high")}
APPLY = ("value", "scale", "offset")
ORDERINGS = ("dependencies", "jacobi")
#: instance names that grid/draw keys reserve
RESERVED = ("simulation", "system")


class ScenarioError(ValueError):
    """A scenario mistake: ``source: key: message`` on one line."""

    def __init__(self, source, key, message):
        self.source, self.key, self.message = str(source), key, message
        super().__init__(f"{self.source}: {key}: {message}" if key else f"{self.source}: {message}")


class OptionError(ValueError):
    """Raised by a system provider for a bad option: ``option`` is the key under [system]."""

    def __init__(self, option, message):
        self.option, self.message = option, message
        super().__init__(f"system.{option}: {message}")


@dataclass(frozen=True)
class SystemSpec:
    """A concrete system: FMU paths, connections, default record list."""
    fmus: dict            # {instance: absolute path str}
    connections: tuple    # (("a.out", "b.in"), ...)
    record: tuple | None = None


#: name -> provider(options, base_dir) -> SystemSpec; options exclude "name"
SystemProvider = Callable[[Mapping[str, Any], Path], SystemSpec]


@dataclass(frozen=True)
class Variation:
    """One varied quantity: a grid axis (``values``) or a random draw (``distribution``)."""
    key: str                    # table key: "plant.m1", "simulation.step", "system.controller", factor name
    kind: str                   # "parameter" | "step" | "system" | "factor"
    targets: tuple = ()         # ("inst.name", ...) for parameter/factor
    apply: str = "value"
    values: tuple | None = None  # grid
    distribution: str | None = None
    args: tuple = ()            # (low, high) or (mean, std)
    source_key: str = ""        # where the scenario declares it (for error messages)
    coefficients: tuple = ()    # per target (factors with apply value/offset): value c*x or base + c*x

    @property
    def column(self):
        if self.kind == "factor":
            return f"factor.{self.key}"
        if self.kind == "step":
            return "step"
        if self.kind == "system":
            return self.key
        return f"draw.{self.key}" if self.apply != "value" else f"param.{self.key}"


@dataclass
class Scenario:
    source: str
    base_dir: Path
    system_name: str | None
    system_options: dict
    fmus: dict | None
    connections: tuple | None
    connect_by_name: bool
    step: float
    stop_time: float
    start_time: float
    ordering: str
    record: tuple | None
    record_every: int
    timeout_s: float | None
    parameters: dict
    metrics: str | None
    metrics_options: dict
    trajectories: dict | None
    seed: int
    samples: int
    paired: bool
    grid: list = field(default_factory=list)      # [Variation] with values, file order
    draws: list = field(default_factory=list)     # [Variation] with distribution, file order
    fingerprint: str = ""

    # -- runs --------------------------------------------------------------------------------------------

    @property
    def grid_size(self) -> int:
        n = 1
        for g in self.grid:
            n *= len(g.values)
        return n

    @property
    def n_runs(self) -> int:
        return self.grid_size * self.samples

    def grid_point(self, index: int) -> list:
        """[(Variation, value)] of grid point ``index`` (the first axis varies slowest)."""
        out = []
        for g in reversed(self.grid):
            index, i = divmod(index, len(g.values))
            out.append((g, g.values[i]))
        return out[::-1]

    def draw(self, sample: int) -> list:
        """[(Variation, value)] of random sample ``sample``: a function of the seed and the sample only."""
        if not self.draws:
            return []
        import numpy as np
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(self.seed, spawn_key=(sample,))))
        out = []
        for d in self.draws:
            a, b = d.args
            if d.distribution == "uniform":
                x = float(rng.uniform(a, b))
            elif d.distribution == "normal":
                x = float(rng.normal(a, b))
            else:
                x = float(math.exp(rng.uniform(math.log(a), math.log(b))))
            out.append((d, x))
        return out

    def run_point(self, run: int):
        """(grid index, sample, draw index) of run ``run``.

        Runs are sample-major (run = sample * grid_size + grid index): raising ``samples`` appends runs and
        keeps every earlier run's index, draw and result, so a campaign can be extended and resumed."""
        if not 0 <= run < self.n_runs:
            raise IndexError(f"run {run} outside 0..{self.n_runs - 1}")
        s, g = divmod(run, self.grid_size)
        return g, s, (s if self.paired else run)


# ----------------------------------------------------------------------------------------------------------
# Loading and validation
# ----------------------------------------------------------------------------------------------------------

def _show(v):
    return json.dumps(v) if isinstance(v, str) else repr(v)


class _Checker:
    def __init__(self, source):
        self.source = source

    def fail(self, key, message):
        raise ScenarioError(self.source, key, message)

    def table(self, v, key):
        if not isinstance(v, dict):
            self.fail(key, f"expected a table, got {_show(v)}")
        return v

    def keys(self, tbl, key, allowed, required=()):
        for k in tbl:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else k, f"unknown key; allowed: {', '.join(allowed)}")
        for k in required:
            if k not in tbl:
                self.fail(f"{key}.{k}" if key else k, "missing")

    def number(self, v, key, positive=False, integer=False, minimum=None):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(key, f"expected {'an integer' if integer else 'a number'}, got {_show(v)}")
        if integer and not isinstance(v, int):
            self.fail(key, f"expected an integer, got {_show(v)}")
        if not math.isfinite(v):
            self.fail(key, f"expected a finite number, got {_show(v)}")
        if positive and not v > 0:
            self.fail(key, f"must be > 0, got {_show(v)}")
        if minimum is not None and v < minimum:
            self.fail(key, f"must be >= {minimum}, got {_show(v)}")
        return v

    def string(self, v, key, choices=None):
        if not isinstance(v, str):
            self.fail(key, f"expected a string, got {_show(v)}")
        if choices is not None and v not in choices:
            self.fail(key, f"must be one of {', '.join(map(_show, choices))}, got {_show(v)}")
        return v

    def value(self, v, key):
        if isinstance(v, (bool, int, float, str)) and not (isinstance(v, float) and not math.isfinite(v)):
            return v
        self.fail(key, f"expected a number, true/false or a string, got {_show(v)}")

    def ref(self, v, key):
        self.string(v, key)
        inst, _, var = v.partition(".")
        if not inst or not var:
            self.fail(key, f"expected 'instance.variable', got {_show(v)}")
        return v


def _leaves(tbl, prefix, is_leaf):
    """Yield (dotted key, leaf) of nested tables; a leaf is what ``is_leaf`` accepts."""
    for k, v in tbl.items():
        key = f"{prefix}.{k}"
        if is_leaf(v):
            yield key, v
        elif isinstance(v, dict):
            yield from _leaves(v, key, is_leaf)
        else:
            yield key, v


def _set_dotted(doc, dotted, value, source):
    parts = dotted.split(".")
    node = doc
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ScenarioError(source, dotted, f"--set: {p} is not a table")
    node[parts[-1]] = value


def parse_override(text, source="--set"):
    """'a.b.c=VALUE' -> ('a.b.c', value parsed as a TOML value, a bare word as a string)."""
    if "=" not in text:
        raise ScenarioError(source, text, "expected KEY=VALUE")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def load(path, systems: Mapping[str, SystemProvider] | None = None, overrides=()) -> Scenario:
    """Read and validate a scenario file; ``overrides`` are 'dotted.key=value' strings (see --set)."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(source, None, f"cannot read: {e.strerror or e}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(source, None, f"not valid TOML: {e}") from None
    for o in overrides:
        key, value = parse_override(o, source)
        _set_dotted(doc, key, value, source)
    return validate(doc, source, path.resolve().parent, systems or {})


def validate(doc, source, base_dir, systems) -> Scenario:
    """The Scenario of a parsed scenario document; the first mistake raises one ScenarioError line."""
    c = _Checker(source)
    c.keys(doc, "", ("system", "simulation", "parameters", "metrics", "trajectories", "campaign"),
           required=("system", "simulation"))
    name, options, fmus, connections, by_name = _system_section(c, doc["system"], base_dir, systems)
    sim = _simulation_section(c, doc["simulation"])
    params = _parameters_section(c, doc.get("parameters", {}), fmus)
    metrics, metrics_options = _metrics_section(c, doc)
    trajectories = _trajectories_section(c, doc, sim["record"])
    seed, samples, paired, grid, draws = _campaign_section(c, doc.get("campaign", {}), name, fmus, params, sim)
    sc = Scenario(source=source, base_dir=base_dir, system_name=name, system_options=options or {},
                  fmus=fmus, connections=connections, connect_by_name=by_name, **sim,
                  parameters=params, metrics=metrics, metrics_options=metrics_options, trajectories=trajectories,
                  seed=seed, samples=samples, paired=paired, grid=grid, draws=draws)
    # every system of the grid must resolve (provider options checked here, before anything runs)
    for g in range(sc.grid_size):
        resolve_system(sc, g, systems)
    # campaign.samples is left out: more samples extend the same campaign (runs are sample-major); so is
    # simulation.timeout_s: a longer limit for the runs left (or retried) does not change a finished run
    ident = _canonical(doc)
    ident.get("campaign", {}).pop("samples", None)
    ident.get("simulation", {}).pop("timeout_s", None)
    sc.fingerprint = hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()
    return sc


def _system_section(c, system, base_dir, systems):
    """[system]: (name, options, fmus, connections, connect_by_name) of a named system or FMUs by path."""
    sysd = {"name": system} if isinstance(system, str) else c.table(system, "system")
    if "name" in sysd:
        name = c.string(sysd["name"], "system.name")
        if name not in systems:
            c.fail("system.name", f"unknown system {_show(name)}; known: {', '.join(map(_show, systems)) or '(none)'}")
        for k in ("fmus", "connections", "connect"):
            if k in sysd:
                c.fail(f"system.{k}", "not allowed with system.name (the named system defines its FMUs)")
        options = {k: c.value(v, f"system.{k}") for k, v in sysd.items() if k != "name"}
        return name, options, None, None, False
    c.keys(sysd, "system", ("fmus", "connections", "connect"), required=("fmus",))
    fm = c.table(sysd["fmus"], "system.fmus")
    if not fm:
        c.fail("system.fmus", "no FMU instances")
    fmus = {}
    for inst, p in fm.items():
        key = f"system.fmus.{inst}"
        if "." in inst or inst in RESERVED:
            c.fail(key, f"instance name must not contain '.' nor be one of {', '.join(RESERVED)}")
        fp = (base_dir / c.string(p, key)).resolve()
        if not fp.is_file():
            c.fail(key, f"FMU file {str(fp)!r} does not exist")
        fmus[inst] = str(fp)
    if "connections" in sysd and "connect" in sysd:
        c.fail("system.connect", "give either connections or connect = \"by-name\", not both")
    if "connect" in sysd:
        c.string(sysd["connect"], "system.connect", ("by-name",))
        return None, None, fmus, _connect_by_name(fmus, c), True
    conns = sysd.get("connections", [])
    if not isinstance(conns, list):
        c.fail("system.connections", f"expected a list of [source, target] pairs, got {_show(conns)}")
    out = []
    for i, pair in enumerate(conns):
        key = f"system.connections[{i}]"
        if not (isinstance(pair, list) and len(pair) == 2):
            c.fail(key, f"expected [\"inst.output\", \"inst.input\"], got {_show(pair)}")
        for r in pair:
            c.ref(r, key)
            if r.split(".", 1)[0] not in fmus:
                c.fail(key, f"unknown instance {_show(r.split('.', 1)[0])}; known: {', '.join(fmus)}")
        out.append((pair[0], pair[1]))
    return None, None, fmus, tuple(out), False


def _simulation_section(c, simulation):
    """[simulation]: the Scenario fields step, stop_time, start_time, ordering, record, record_every, timeout_s."""
    sim = c.table(simulation, "simulation")
    c.keys(sim, "simulation", ("step", "stop_time", "start_time", "ordering", "record", "record_every",
                               "timeout_s"), required=("step", "stop_time"))
    step = float(c.number(sim["step"], "simulation.step", positive=True))
    stop_time = float(c.number(sim["stop_time"], "simulation.stop_time"))
    start_time = float(c.number(sim.get("start_time", 0.0), "simulation.start_time"))
    if not stop_time > start_time:
        c.fail("simulation.stop_time", f"must be greater than start_time ({start_time!r}), got {stop_time!r}")
    ordering = c.string(sim.get("ordering", "dependencies"), "simulation.ordering", ORDERINGS)
    record = None
    if "record" in sim:
        if not isinstance(sim["record"], list) or not sim["record"]:
            c.fail("simulation.record", f"expected a non-empty list of 'inst.var', got {_show(sim['record'])}")
        record = tuple(c.ref(r, f"simulation.record[{i}]") for i, r in enumerate(sim["record"]))
    record_every = c.number(sim.get("record_every", 1), "simulation.record_every", integer=True, minimum=1)
    _check_step(c, step, start_time, stop_time, "simulation.step")
    timeout_s = None
    if "timeout_s" in sim:
        timeout_s = float(c.number(sim["timeout_s"], "simulation.timeout_s", positive=True))
    return {"step": step, "stop_time": stop_time, "start_time": start_time, "ordering": ordering,
            "record": record, "record_every": record_every, "timeout_s": timeout_s}


def _parameters_section(c, parameters, fmus):
    """[parameters.INST]: base values {instance: {name: value}}."""
    params = {}
    for inst, vals in c.table(parameters, "parameters").items():
        c.table(vals, f"parameters.{inst}")
        if fmus is not None and inst not in fmus:
            c.fail(f"parameters.{inst}", f"unknown instance; known: {', '.join(fmus)}")
        params[inst] = {}
        for k, v in _flat(vals, ""):
            params[inst][k] = c.value(v, f"parameters.{inst}.{k}")
    return params


def _metrics_section(c, doc):
    """[metrics]: ("module:function" or None, options)."""
    if "metrics" not in doc:
        return None, {}
    m = c.table(doc["metrics"], "metrics")
    c.keys(m, "metrics", ("function", "options"), required=("function",))
    metrics = c.string(m["function"], "metrics.function")
    mod, _, fn = metrics.partition(":")
    if not mod or not fn:
        c.fail("metrics.function", f"expected 'module:function', got {_show(metrics)}")
    return metrics, dict(c.table(m.get("options", {}), "metrics.options"))


def _trajectories_section(c, doc, record):
    """[trajectories]: {"every", "variables"} or None."""
    if "trajectories" not in doc:
        return None
    t = c.table(doc["trajectories"], "trajectories")
    c.keys(t, "trajectories", ("every", "variables"), required=("every", "variables"))
    every = float(c.number(t["every"], "trajectories.every", positive=True))
    if not isinstance(t["variables"], list) or not t["variables"]:
        c.fail("trajectories.variables", f"expected a non-empty list of 'inst.var', got {_show(t['variables'])}")
    variables = tuple(c.ref(v, f"trajectories.variables[{i}]") for i, v in enumerate(t["variables"]))
    if record is not None:
        for i, v in enumerate(variables):
            if v not in record:
                c.fail(f"trajectories.variables[{i}]", f"{v} is not in simulation.record")
    return {"every": every, "variables": variables}


class _Targets:
    """What a grid axis, draw or factor may vary, each quantity by one key only."""

    def __init__(self, c, system_name, fmus):
        self.c, self.system_name, self.fmus = c, system_name, fmus
        self.seen = {}

    def kind(self, key, dotted):
        inst = dotted.split(".", 1)[0]
        if inst == "simulation":
            if dotted != "simulation.step":
                self.c.fail(key, "only simulation.step can be varied")
            return "step"
        if inst == "system":
            if self.system_name is None:
                self.c.fail(key, "system options can be varied only for a named system (system.name)")
            return "system"
        if "." not in dotted:
            self.c.fail(key, "expected INSTANCE.PARAMETER")
        if self.fmus is not None and inst not in self.fmus:
            self.c.fail(key, f"unknown instance {_show(inst)}; known: {', '.join(self.fmus)}")
        return "parameter"

    def claim(self, key, target):
        if target in self.seen:
            self.c.fail(key, f"{target} is already varied by {self.seen[target]}")
        self.seen[target] = key


def _campaign_section(c, campaign, system_name, fmus, params, sim):
    """[campaign]: (seed, samples, paired, grid, draws); grid and draws as [Variation] in file order."""
    camp = c.table(campaign, "campaign")
    c.keys(camp, "campaign", ("seed", "samples", "paired", "grid", "draws", "factors"))
    seed = c.number(camp.get("seed", 0), "campaign.seed", integer=True, minimum=0)
    samples = c.number(camp.get("samples", 1), "campaign.samples", integer=True, minimum=1)
    paired = camp.get("paired", True)
    if not isinstance(paired, bool):
        c.fail("campaign.paired", f"expected true or false, got {_show(paired)}")
    targets = _Targets(c, system_name, fmus)
    grid = _grid_axes(c, c.table(camp.get("grid", {}), "campaign.grid"), targets, sim)
    draws = _draws(c, c.table(camp.get("draws", {}), "campaign.draws"), targets, params)
    f_grid, f_draws = _factors(c, c.table(camp.get("factors", {}), "campaign.factors"), targets, params)
    return seed, samples, paired, grid + f_grid, draws + f_draws


def _grid_axes(c, gtab, targets, sim):
    grid = []
    for key, values in _leaves(gtab, "campaign.grid", lambda v: not isinstance(v, dict)):
        dotted = key[len("campaign.grid."):]
        kind = targets.kind(key, dotted)
        if not isinstance(values, list) or not values:
            c.fail(key, f"expected a non-empty list of values, got {_show(values)}")
        vals = tuple(_grid_value(c, v, f"{key}[{i}]", kind) for i, v in enumerate(values))
        if len({type(v) for v in vals}) > 1:
            c.fail(key, "values must all be of one type")
        if len(set(vals)) != len(vals):
            c.fail(key, "values repeat")
        targets.claim(key, dotted)
        if kind == "step":
            for i, h in enumerate(vals):
                _check_step(c, h, sim["start_time"], sim["stop_time"], f"{key}[{i}]")
        grid.append(Variation(dotted, kind, (dotted,) if kind == "parameter" else (), "value", values=vals,
                              source_key=key))
    return grid


def _draws(c, dtab, targets, params):
    draws = []
    draw_keys = {"distribution", "apply"} | set(_all_args())
    for key, spec in _leaves(dtab, "campaign.draws", lambda v: isinstance(v, dict) and bool(draw_keys & set(v))):
        dotted = key[len("campaign.draws."):]
        if targets.kind(key, dotted) != "parameter":
            c.fail(key, f"{dotted} can only be swept (campaign.grid), not drawn")
        c.table(spec, key)
        dist, args, apply = _distribution(c, spec, key, ("distribution", "apply") + _all_args(), "value")
        _need_base(c, params, dotted, apply, f"{key}.apply")
        targets.claim(key, dotted)
        draws.append(Variation(dotted, "parameter", (dotted,), apply, distribution=dist, args=args, source_key=key))
    return draws


def _factors(c, ftab, targets, params):
    """[campaign.factors.NAME]: (grid axes, draws), each a factor applied to several parameters."""
    grid, draws = [], []
    for fname, spec in ftab.items():
        key = f"campaign.factors.{fname}"
        c.table(spec, key)
        if "targets" not in spec:
            c.fail(f"{key}.targets", "missing")
        tg = spec["targets"]
        if not isinstance(tg, list) or not tg:
            c.fail(f"{key}.targets", f"expected a non-empty list of 'inst.name', got {_show(tg)}")
        names = []
        for i, t in enumerate(tg):
            c.ref(t, f"{key}.targets[{i}]")
            if targets.kind(f"{key}.targets[{i}]", t) != "parameter":
                c.fail(f"{key}.targets[{i}]", "a factor applies to parameters only")
            targets.claim(f"{key}.targets[{i}]", t)
            names.append(t)
        if ("values" in spec) == ("distribution" in spec):
            c.fail(key, "give either values = [...] (a grid) or a distribution")
        apply = c.string(spec.get("apply", "scale"), f"{key}.apply", APPLY)
        coefficients = _coefficients(c, spec, key, len(names), apply)
        for t in names:
            _need_base(c, params, t, apply, f"{key}.apply")
        if "values" in spec:
            c.keys(spec, key, ("targets", "coefficients", "apply", "values"))
            vals = spec["values"]
            if not isinstance(vals, list) or not vals:
                c.fail(f"{key}.values", f"expected a non-empty list of numbers, got {_show(vals)}")
            vals = tuple(float(c.number(v, f"{key}.values[{i}]")) for i, v in enumerate(vals))
            if len(set(vals)) != len(vals):
                c.fail(f"{key}.values", "values repeat")
            grid.append(Variation(fname, "factor", tuple(names), apply, coefficients=coefficients, values=vals,
                                  source_key=key))
        else:
            dist, args, _ = _distribution(c, spec, key, ("targets", "coefficients", "apply", "distribution")
                                          + _all_args(), apply)
            draws.append(Variation(fname, "factor", tuple(names), apply, coefficients=coefficients,
                                   distribution=dist, args=args, source_key=key))
    return grid, draws


def _coefficients(c, spec, key, n_targets, apply):
    if "coefficients" not in spec:
        return (1.0,) * n_targets
    co = spec["coefficients"]
    if not isinstance(co, list) or len(co) != n_targets:
        c.fail(f"{key}.coefficients", f"expected a list of {n_targets} numbers (one per target), got {_show(co)}")
    coefficients = tuple(float(c.number(x, f"{key}.coefficients[{i}]")) for i, x in enumerate(co))
    if apply == "scale":
        c.fail(f"{key}.coefficients", "coefficients apply to \"value\" (c x) and \"offset\" (base + c x), "
                                      "not to \"scale\"")
    return coefficients


def default_timeout_s(step, start_time, stop_time):
    """A run's time limit [s] without simulation.timeout_s: 60 s plus 1 ms per macro step (about 25 times
    what a step of three Python FMUs takes on a loaded 2-core machine), so only a hung run reaches it."""
    return 60.0 + 1e-3 * round((stop_time - start_time) / step)


def _flat(tbl, prefix):
    """Parameter names may contain dots (nominal.m1): TOML dotted keys nest them; flatten back."""
    for k, v in tbl.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _flat(v, f"{name}.")
        else:
            yield name, v


def _canonical(doc):
    if isinstance(doc, dict):
        return {k: _canonical(v) for k, v in doc.items()}
    if isinstance(doc, list):
        return [_canonical(v) for v in doc]
    if isinstance(doc, float):
        return repr(doc)
    return doc


def _all_args():
    return tuple(sorted({a for args in DISTRIBUTIONS.values() for a in args}))


def _grid_value(c, v, key, kind):
    if kind == "step":
        return float(c.number(v, key, positive=True))
    if kind == "system":
        return c.value(v, key)
    v = c.value(v, key)
    return float(v) if isinstance(v, int) and not isinstance(v, bool) else v


def _check_step(c, h, start, stop, key):
    ratio = (stop - start) / h
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * n:
        c.fail(key, f"step {h!r} does not divide [{start!r}, {stop!r}] into whole steps ((stop - start) / step "
                    f"= {ratio!r})")


def _distribution(c, spec, key, allowed, default_apply):
    if "distribution" not in spec:
        c.fail(f"{key}.distribution", f"missing; one of {', '.join(map(_show, DISTRIBUTIONS))}")
    dist = c.string(spec.get("distribution"), f"{key}.distribution", tuple(DISTRIBUTIONS))
    names = DISTRIBUTIONS[dist]
    for k in spec:
        if k not in allowed or (k in _all_args() and k not in names):
            c.fail(f"{key}.{k}", f"unknown key for distribution {_show(dist)}; it takes {', '.join(names)}")
    for k in names:
        if k not in spec:
            c.fail(f"{key}.{k}", f"missing (distribution {_show(dist)} takes {', '.join(names)})")
    a = float(c.number(spec[names[0]], f"{key}.{names[0]}"))
    b = float(c.number(spec[names[1]], f"{key}.{names[1]}"))
    if dist == "normal":
        if not b > 0:
            c.fail(f"{key}.std", f"must be > 0, got {b!r}")
    else:
        if dist == "log-uniform" and not a > 0:
            c.fail(f"{key}.low", f"must be > 0 for a log-uniform distribution, got {a!r}")
        if not b > a:
            c.fail(f"{key}.high", f"must be greater than low ({a!r}), got {b!r}")
    apply = c.string(spec.get("apply", default_apply), f"{key}.apply", APPLY)
    return dist, (a, b), apply


def _need_base(c, params, target, apply, key):
    if apply == "value":
        return
    inst, name = target.split(".", 1)
    base = params.get(inst, {}).get(name)
    if base is None:
        c.fail(key, f"{_show(apply)} needs a base value parameters.{inst}.{name}")
    if isinstance(base, bool) or not isinstance(base, (int, float)):
        c.fail(key, f"{_show(apply)} needs a numeric base value, parameters.{inst}.{name} = {_show(base)}")


def _connect_by_name(fmus, c):
    """Every input connected to the one output of the same name in another instance."""
    from fmpy import read_model_description
    outputs, inputs = {}, []
    for inst, path in fmus.items():
        try:
            md = read_model_description(path, validate=False)
        except Exception as e:  # noqa: BLE001 - any reading problem is a scenario error here
            c.fail(f"system.fmus.{inst}", f"cannot read the model description: {e}")
        for v in md.modelVariables:
            if v.causality == "output":
                outputs.setdefault(v.name, []).append(inst)
            elif v.causality == "input":
                inputs.append((inst, v.name))
    conns = []
    for inst, var in inputs:
        src = [i for i in outputs.get(var, []) if i != inst]
        if not src:
            c.fail("system.connect", f"input {inst}.{var}: no other instance has an output named {var!r}")
        if len(src) > 1:
            c.fail("system.connect", f"input {inst}.{var}: several outputs named {var!r} ({', '.join(src)})")
        conns.append((f"{src[0]}.{var}", f"{inst}.{var}"))
    return tuple(conns)


def resolve_system(sc: Scenario, grid_index: int, systems: Mapping[str, SystemProvider]) -> SystemSpec:
    """The concrete system of grid point ``grid_index`` (named systems: through their provider)."""
    if sc.system_name is None:
        return SystemSpec(dict(sc.fmus), tuple(sc.connections), sc.record)
    options = dict(sc.system_options)
    for g, v in sc.grid_point(grid_index):
        if g.kind == "system":
            options[g.key.split(".", 1)[1]] = v
    try:
        spec = systems[sc.system_name](options, sc.base_dir)
    except OptionError as e:
        raise ScenarioError(sc.source, f"system.{e.option}", e.message) from None
    for inst in sc.parameters:
        if inst not in spec.fmus:
            raise ScenarioError(sc.source, f"parameters.{inst}",
                                f"unknown instance; system {_show(sc.system_name)} has {', '.join(spec.fmus)}")
    for v in sc.grid + sc.draws:
        for t in v.targets:
            if t.split(".", 1)[0] not in spec.fmus:
                raise ScenarioError(sc.source, v.source_key, f"unknown instance {_show(t.split('.', 1)[0])}; "
                                    f"system {_show(sc.system_name)} has {', '.join(spec.fmus)}")
    return spec
