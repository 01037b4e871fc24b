"""The names the C++ core defines, as it exports them: the solver options (name, type, default,
allowed range or choices, SI unit, one-line doc), the kernels and the failure criteria.

They are written once, in C++ (the option table in ``solver/Options.h``, ``kernel_table`` in
``kernels/Kernels.h``, ``failure_criterion_table`` in ``fracture/FailureCriteria.h``); the
Simulation's keywords, the case parameter tables, the CLI's choices, ``kernels.KERNEL_NAMES``,
``fracture.CRITERIA`` and docs/options.md are made from what this module reads.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import _core

_TYPES = {"float": float, "int": int, "bool": bool, "str": str}


@dataclass(frozen=True)
class Option:
    """A solver option. ``low``/``high``: allowed range (None: unbounded; ``*_open``: strict);
    ``choices``: the names a string option takes; ``case_parameter``: every case offers it (the
    others are set by a case's own set-up, such as spacing and plane, or left to the Simulation API)."""
    name: str
    type: type
    default: object
    unit: str
    doc: str
    case_parameter: bool
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None

    @property
    def required(self) -> bool:
        """Whether the default lies outside the allowed range (spacing: it must be given)."""
        if self.type not in (int, float):
            return False
        d = self.default
        return ((self.low is not None and (d <= self.low if self.low_open else d < self.low)) or
                (self.high is not None and (d >= self.high if self.high_open else d > self.high)))


@dataclass(frozen=True)
class KernelInfo:
    """A smoothing kernel: its name, support radius in units of h and a one-line doc."""
    name: str
    support: float
    doc: str


@dataclass(frozen=True)
class CriterionInfo:
    """A failure criterion: its name, the parameters it reads (keywords of
    ``fracture.FailureCriterion``) and a one-line doc."""
    name: str
    parameters: tuple
    doc: str


@dataclass(frozen=True)
class FailureParameterInfo:
    """A parameter of the failure criteria: keyword, SI unit ("" dimensionless) and doc."""
    name: str
    unit: str
    doc: str


OPTIONS: tuple[Option, ...] = tuple(Option(**{**row, "type": _TYPES[row["type"]]}) for row in _core.option_table())
OPTION_NAMES: tuple[str, ...] = tuple(o.name for o in OPTIONS)
KERNELS: tuple[KernelInfo, ...] = tuple(KernelInfo(**row) for row in _core.kernel_table())
KERNEL_NAMES: tuple[str, ...] = tuple(k.name for k in KERNELS)
FAILURE_CRITERIA: tuple[CriterionInfo, ...] = tuple(CriterionInfo(**row) for row in _core.failure_criterion_table())
CRITERION_NAMES: tuple[str, ...] = tuple(c.name for c in FAILURE_CRITERIA)
FAILURE_PARAMETERS: tuple[FailureParameterInfo, ...] = tuple(
    FailureParameterInfo(**row) for row in _core.failure_parameter_table())


def option(name: str) -> Option:
    """The option called ``name``; ValueError naming the known ones otherwise."""
    for o in OPTIONS:
        if o.name == name:
            return o
    raise ValueError(f"unknown option {name!r} (allowed: {', '.join(OPTION_NAMES)})")


def _spelled(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)


def options_doc(indent: str = "    ") -> str:
    """One line per option, ``name = default unit: doc`` (``name (unit, required)`` where the
    default is outside the range), for docstrings."""
    def head(o: Option) -> str:
        if o.required:
            return f"{o.name} ({o.unit + ', ' if o.unit else ''}required)"
        return f"{o.name} = {_spelled(o.default)}{' ' + o.unit if o.unit else ''}"
    return "\n".join(f"{indent}{head(o)}: {o.doc}" for o in OPTIONS)
