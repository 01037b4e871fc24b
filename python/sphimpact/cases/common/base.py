"""The case template: parameters -> particles -> scheme -> run -> post-process.

Every case is a ``Case`` made of the same five stages, which ``Case.execute`` runs in this order:

1. parameters: the case's table of ``Parameter`` (name, default, unit, allowed range, doc); the CLI
   and Python callers set them by name, every value is checked once, before anything runs, with a
   one-line message that names the parameter and its allowed range; then ``derive`` fills the
   values whose default is derived from others and checks what needs several of them (geometry);
2. particles(p) -> ``Setup``: the discretisation (bodies: positions, materials, initial velocities,
   kinds; per-particle fields; the indices the probes and the analysis need);
3. scheme(p, setup) -> the solver with its numerical options, the bodies in it;
4. simulate(p, solver, setup, out) -> the recorded time series (results.h5 written as it goes);
5. post_process(p, solver, setup, series, out) -> the named result figures (and the plots).

``execute`` then writes summary.json: ``case``, every parameter of the run (derived values
resolved) under ``parameters``, the figures under ``results``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ...names import OPTIONS


class ParameterError(ValueError):
    """Bad input: the message names the parameter and what is allowed."""


# Magnitudes no SI input of these cases comes near: beyond them the derived quantities (L^3, counts
# of dx) overflow or underflow to zero, so a value is refused here, naming itself, not deep inside.
MAGNITUDE = (1e-100, 1e100)


@dataclass(frozen=True)
class Parameter:
    name: str
    default: Any
    unit: str = ""
    doc: str = ""
    low: float | None = None          # allowed range; None = unbounded
    high: float | None = None
    low_open: bool = False            # True: value must be > low (else >= low)
    high_open: bool = False
    choices: tuple | None = None      # for strings

    @property
    def type(self) -> type:
        return type(self.default)

    def describe_range(self) -> str:
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.type is bool:
            return "true or false"
        lo = "" if self.low is None else ("(" if self.low_open else "[") + f"{self.low:g}"
        hi = "" if self.high is None else f"{self.high:g}" + (")" if self.high_open else "]")
        if self.low is not None and self.high is not None:
            return f"in {lo}, {hi}"
        if self.low is not None:
            return ("> " if self.low_open else ">= ") + f"{self.low:g}"
        if self.high is not None:
            return ("< " if self.high_open else "<= ") + f"{self.high:g}"
        return "any finite value"

    def parse(self, raw: Any) -> Any:
        """Convert (from a string when given one) and check the range; ParameterError otherwise."""
        unit = f" {self.unit}" if self.unit else ""
        t = self.type
        try:
            if t is bool:
                if isinstance(raw, str):
                    low = raw.strip().lower()
                    if low not in ("true", "false", "1", "0", "yes", "no", "on", "off"):
                        raise ValueError
                    value = low in ("true", "1", "yes", "on")
                elif isinstance(raw, bool):
                    value = raw
                else:
                    raise ValueError
            elif t is int:
                if isinstance(raw, bool):
                    raise ValueError
                value = int(raw) if isinstance(raw, str) else raw
                if not isinstance(value, int) or (isinstance(raw, float) and raw != int(raw)):
                    raise ValueError
            elif t is float:
                if isinstance(raw, bool):
                    raise ValueError
                value = float(raw)
            else:
                # Surrounding blanks are never part of a name or a path, and the CLI strips them from
                # --set values: the API and the command line read a value alike.
                value = str(raw).strip()
        except (TypeError, ValueError):
            raise ParameterError(f"{self.name}: expected {t.__name__} ({self.describe_range()}{unit}), "
                                 f"got {raw!r}") from None
        if t in (int, float):
            bad = not math.isfinite(value)
            if self.low is not None:
                bad = bad or (value <= self.low if self.low_open else value < self.low)
            if self.high is not None:
                bad = bad or (value >= self.high if self.high_open else value > self.high)
            if bad:
                raise ParameterError(f"{self.name}: must be {self.describe_range()}{unit}, got {raw!r}")
            if value != 0 and not MAGNITUDE[0] <= abs(value) <= MAGNITUDE[1]:
                raise ParameterError(f"{self.name}: must be 0 or of magnitude {MAGNITUDE[0]:g} to {MAGNITUDE[1]:g}"
                                     f"{unit}, got {raw!r}")
        if self.choices and value not in self.choices:
            raise ParameterError(f"{self.name}: must be {self.describe_range()}, got {raw!r}")
        return value


def spelled(v) -> str:
    """A value as ``--set`` and TOML spell it (the shortest form that reads back the same)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        short = f"{v:g}"
        return short if float(short) == v else repr(v)
    return str(v)


def require_whole_multiples(params: dict, keys, dx: float, *, radii: bool = False) -> None:
    """Lengths that a cell-centred lattice must fill exactly: each a whole number (>= 2) of dx; with
    radii, diameters filled from the axis of a body of revolution, each half a whole number of dx."""
    for key in keys:
        n = (0.5 if radii else 1.0) * params[key] / dx
        if abs(n - round(n)) > 1e-6 * n or round(n) < 2:
            what = "half of it (the radius) must be" if radii else "must be"
            raise ParameterError(f"{key}: {what} a whole number (>= 2) of dx = {dx:g} m, got {params[key]:g} m")


def nonlocal_parameter(default: float = 0.0) -> Parameter:
    """The ``nonlocal_radius`` entry of a fracturing case's table (m)."""
    return Parameter("nonlocal_radius", default, "m", "R of the nonlocal average of the damage state a bond's onset "
                     "reads (0: local; else at least 2 dx)", low=0.0)


def require_nonlocal_radius(params: dict) -> None:
    """A fracturing case's ``nonlocal_radius`` R is 0 (local) or at least 2 dx, dx its finest spacing
    (``dx_fine`` where a case grades its body): ParameterError (one line, naming R and dx) otherwise,
    before anything is built (the core refuses it too)."""
    radius, dx = params.get("nonlocal_radius", 0.0), params.get("dx_fine") or params.get("dx")
    if dx is not None and 0.0 < radius < 2.0 * dx:
        raise ParameterError(f"nonlocal_radius: must be 0 (local) or at least 2 dx = {2.0 * dx:g} m, got R = "
                             f"{radius:g} m with dx = {dx:g} m")


def option_parameter(option) -> Parameter:
    """The case parameter of one solver option of the core's table (``sphimpact.names.Option``):
    its name, default, unit, range or choices and doc as the core has them."""
    return Parameter(option.name, option.default, option.unit, option.doc, low=option.low, high=option.high,
                     low_open=option.low_open, high_open=option.high_open, choices=option.choices)


# Numerical options every solid case accepts: the solver options the core's table marks as case
# parameters (they map onto sphimpact.Simulation options), then the run's own threads and frames.
SOLVER_OPTION_KEYS = tuple(o.name for o in OPTIONS if o.case_parameter)
NUMERICAL_PARAMETERS = tuple(option_parameter(o) for o in OPTIONS if o.case_parameter) + (
    Parameter("threads", 0, doc="OpenMP threads (0 = all available)", low=0),
    Parameter("frames", 40, doc="particle-field frames written to results.h5", low=1),
)


def numerical_parameters(**defaults) -> tuple:
    """NUMERICAL_PARAMETERS with some defaults changed (a case's own choice, documented there)."""
    import dataclasses
    unknown = set(defaults) - {q.name for q in NUMERICAL_PARAMETERS}
    if unknown:
        raise KeyError(f"not numerical parameters: {sorted(unknown)}")
    return tuple(dataclasses.replace(q, default=defaults[q.name]) if q.name in defaults else q
                 for q in NUMERICAL_PARAMETERS)


@dataclass
class Body:
    """One body of a Setup, as ``Simulation.add_body`` takes it: positions (n, dim) m; velocities
    (n, dim) or one (dim,) vector for all, m/s; kinds; volumes (None: the lattice's, dx^dim or
    dx^2 r; else per particle, e.g. ``lattice.from_outline(..., volumes=True)``'s); spacing (None:
    the Setup's; else per particle, m, a graded body)."""
    name: str
    positions: Any
    material: Any
    velocities: Any = None
    kinds: Any = None
    volumes: Any = None
    spacing: Any = None  # a graded body's per-particle spacing, m (lattice.graded); None: the Setup's


@dataclass
class Setup:
    """What the particles stage hands to the scheme: the bodies (added in order), rigid planes,
    per-particle fields set once they are all in (e.g. ``added_mass``), and ``info``, the case's own indices and
    values for its probes and analysis. dim, spacing, plane and geometry are the simulation's
    (``geometry="axisymmetric"``: 2D bodies of revolution about y, every extensive quantity per radian)."""
    dim: int = 2
    spacing: float = 0.0
    plane: str = "strain"  # the Simulation's default
    geometry: str = "planar"
    bodies: list = field(default_factory=list)
    fields: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    surfaces: dict = field(default_factory=dict)   # name -> (vertices m, cells): written beside the particles
    planes: list = field(default_factory=list)     # rigid planes (point m, outward normal), Simulation.add_rigid_plane


@dataclass
class Output:
    """Where and how a run writes: the case's name (stored in results.h5), the directory, quiet,
    its checkpoints (``restart``: a ``sphimpact.checkpoint.Restart`` or None); ``started``: the wall
    clock (time.perf_counter) when the scheme stage began, from which the run's wall_seconds count;
    ``max_steps``: the run ends after that many time steps (None: at its end time or its stop rule);
    ``stats``: the run statistics (particles, steps, wall time) once the simulate stage is done;
    ``surfaces``: the setup's, written to results.h5 and its XDMF beside the particles."""
    case: str
    out_dir: str
    quiet: bool = True
    stats: dict = field(default_factory=dict)
    restart: Any = None
    started: float | None = None
    max_steps: int | None = None
    surfaces: dict = field(default_factory=dict)


def json_safe(value):
    """``value`` as strict JSON holds it: numpy scalars as Python ones, a non-finite float (a figure
    a run cannot measure) as None (null), in dicts, lists and tuples too."""
    if type(value).__module__ == "numpy" and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def write_summary(out_dir: str, case: str, params: dict, results: dict) -> dict:
    """summary.json: the case, every parameter of the run under ``parameters`` and the named result
    figures under ``results``, strict JSON (a figure the run cannot measure, NaN here, is null
    there); returns that dict."""
    summary = {"case": case, "parameters": dict(params), "results": dict(results)}
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(json_safe(summary), f, indent=2, sort_keys=True, allow_nan=False)
    return summary


def _same(p: dict) -> dict:
    return p


@dataclass
class Case:
    """A runnable problem: its parameter table, the stages of the template (module docstring) and
    ``outcomes``, the summary's true/false keys (checked by ``check_outcome``).
    ``run(overrides, out_dir, quiet)`` resolves the parameters and executes the stages; it returns
    the summary (the dict written to summary.json)."""
    name: str
    description: str
    parameters: tuple
    particles: Callable = field(repr=False)
    scheme: Callable = field(repr=False)
    simulate: Callable = field(repr=False)
    post_process: Callable = field(repr=False)
    derive: Callable = field(default=_same, repr=False)
    outcomes: tuple = ()   # the summary's true/false keys (what ``sphimpact limit --outcome`` may search)

    def parameter(self, key: str) -> Parameter:
        for p in self.parameters:
            if p.name == key:
                return p
        raise ParameterError(f"{key}: unknown parameter of case '{self.name}' "
                             f"(known: {', '.join(p.name for p in self.parameters)})")

    def check_outcome(self, key: str) -> None:
        """ParameterError (one line) unless ``key`` is one of the case's true/false summary keys."""
        if key not in self.outcomes:
            raise ParameterError(f"--outcome: {key!r} is not a true/false summary key of case '{self.name}' "
                                 f"(allowed: {', '.join(self.outcomes) or 'none'})")

    def resolve(self, overrides: dict | None = None) -> dict:
        """Defaults updated with the overrides (strings or values), every value checked."""
        values = {p.name: p.default for p in self.parameters}
        for key, raw in (overrides or {}).items():
            values[key] = self.parameter(key).parse(raw)
        return values

    def execute(self, params: dict, out_dir: str = "results", quiet: bool = True, restart=None,
                max_steps: int | None = None) -> dict:
        """The template on resolved parameters: derive -> particles -> scheme -> simulate ->
        post-process, then summary.json (the run statistics of ``series["_stats"]`` join the
        results). ``restart``: checkpoints to write, and the one to continue from
        (``sphimpact.checkpoint.Restart``). ``max_steps``: end the run after that many time steps
        (a quick look at a set-up: the summary holds what so short a run measures)."""
        if max_steps is not None and max_steps < 1:
            raise ParameterError(f"max_steps: must be an integer >= 1, got {max_steps}")
        p = self.derive(params)
        require_nonlocal_radius(p)
        setup = self.particles(p)
        started = time.perf_counter()
        solver = self.scheme(p, setup)
        if restart is not None:
            restart = dataclasses.replace(restart, params=dict(params))
        out = Output(self.name, out_dir, quiet, restart=restart, started=started, max_steps=max_steps,
                     surfaces=setup.surfaces)
        os.makedirs(out_dir, exist_ok=True)
        series = self.simulate(p, solver, setup, out)
        out.stats = {k: v for k, v in series.pop("_stats", {}).items() if k != "results"}
        results = {**self.post_process(p, solver, setup, series, out), **out.stats}
        return write_summary(out_dir, self.name, p, results)

    def run(self, overrides: dict | None = None, out_dir: str = "results", quiet: bool = True,
            max_steps: int | None = None) -> dict:
        return self.execute(self.resolve(overrides), out_dir, quiet, max_steps=max_steps)
