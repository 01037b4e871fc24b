"""The case template: typed, validated parameters -> particles -> solver -> run -> post-process.

A case declares its parameters (name, default, unit, allowed range); the CLI and Python callers set
them by name, and every value is checked once, before anything runs, with a one-line message that
names the parameter and its allowed range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable


class ParameterError(ValueError):
    """Bad input: the message names the parameter and what is allowed."""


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
                value = str(raw)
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
        if self.choices and value not in self.choices:
            raise ParameterError(f"{self.name}: must be {self.describe_range()}, got {raw!r}")
        return value


def require_whole_multiples(params: dict, keys, dx: float) -> None:
    """Lengths that a cell-centred lattice must fill exactly: each a whole number (>= 2) of dx."""
    for key in keys:
        n = params[key] / dx
        if abs(n - round(n)) > 1e-6 * n or round(n) < 2:
            raise ParameterError(f"{key}: must be a whole number (>= 2) of dx = {dx:g} m, got {params[key]:g} m")


# Numerical options every solid case accepts (they map onto sphimpact.Simulation options).
NUMERICAL_PARAMETERS = (
    Parameter("kernel", "cubic_spline", doc="smoothing kernel", choices=("cubic_spline", "wendland_c2", "quintic")),
    Parameter("h_factor", 1.3, doc="smoothing length h / dx", low=0.8, high=3.0),
    Parameter("cfl", 0.3, doc="Courant factor of the automatic time step", low=0.0, high=1.0, low_open=True),
    Parameter("av_alpha", 1.0, doc="artificial viscosity, linear coefficient", low=0.0),
    Parameter("av_beta", 1.0, doc="artificial viscosity, quadratic coefficient", low=0.0),
    Parameter("as_epsilon", 0.3, doc="artificial stress factor (0 = off)", low=0.0, high=1.0),
    Parameter("xsph", False, doc="XSPH position smoothing"),
    Parameter("xsph_epsilon", 0.5, doc="XSPH factor", low=0.0, high=1.0),
    Parameter("kernel_correction", True, doc="corrected kernel gradients (Bonet-Lok)"),
    Parameter("formulation", "updated", doc="updated- or total-Lagrangian SPH", choices=("updated", "total")),
    Parameter("hourglass_alpha", 1.0, doc="total-Lagrangian hourglass penalty (0 = off)", low=0.0, high=100.0),
    Parameter("hourglass_yield", True, doc="hourglass spring of plastic pairs yields at their flow stress"),
    Parameter("gradient_order", 1, doc="total-Lagrangian reference gradient: 1 corrected kernel gradient, "
              "2 quadratic-consistent (MLS) weights", low=1, high=2),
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


SOLVER_OPTION_KEYS = ("kernel", "h_factor", "cfl", "av_alpha", "av_beta", "as_epsilon", "xsph",
                      "xsph_epsilon", "kernel_correction", "formulation", "hourglass_alpha", "hourglass_yield",
                      "gradient_order")


@dataclass
class Case:
    """A runnable problem: ``run(params, out_dir, quiet)`` returns the summary dict."""
    name: str
    description: str
    parameters: tuple
    runner: Callable = field(repr=False)

    def parameter(self, key: str) -> Parameter:
        for p in self.parameters:
            if p.name == key:
                return p
        raise ParameterError(f"{key}: unknown parameter of case '{self.name}' "
                             f"(known: {', '.join(p.name for p in self.parameters)})")

    def resolve(self, overrides: dict | None = None) -> dict:
        """Defaults updated with the overrides (strings or values), every value checked."""
        values = {p.name: p.default for p in self.parameters}
        for key, raw in (overrides or {}).items():
            values[key] = self.parameter(key).parse(raw)
        return values

    def run(self, overrides: dict | None = None, out_dir: str = "results", quiet: bool = True) -> dict:
        return self.runner(self.resolve(overrides), out_dir, quiet)
