"""Thresholds: the value of one case parameter at which a true/false summary key flips (a ballistic
limit: the impact velocity that separates "stopped" from "perforated").

``search`` is the logic alone, on any ``evaluate(values) -> outcomes``: it first runs both ends of
the bracket; if they do not straddle the threshold it widens the bracket outward (at most
``max_widen`` times, doubling its width each time, inside the parameter's allowed range); then
each round runs ``k`` values evenly inside the bracket at once (k = 1: bisection; k-section with
k workers shrinks the bracket k + 1 times a round) until its width is at most ``tol`` times its
midpoint, the estimate. The outcome is taken as false below the threshold and true above
(``true_above=False`` for the other way round). After every round the bracket is the first flip:
``hi`` the lowest value whose outcome is true and ``lo`` the highest false value below it; if a
false outcome lies above a true one the outcomes are not monotone in the parameter, which is
reported (a warning and ``monotone: false``), the search going on in that first bracket. Runs that
fail count as neither and are listed.

``find_limit`` wires it to a ``sweep.Pool`` and writes DIR/limit.json after every round: ``limit``,
``bracket``, ``runs`` (value, parameters, outcome, residual velocity, status, directory), the
search's settings and state, and, where the runs report a residual velocity, ``recht_ipson``
(``ballistic.fit_recht_ipson`` over the true runs; ``fit_points`` extra runs above the limit feed
it). Because the values a round asks for depend only on the outcomes before it, the same command
with any number of workers (for the same k) runs the same values, and a killed search started
again reuses every finished run, and continues an unfinished one from its checkpoint (the pool's
``checkpoint_every``, the CLI's ``--checkpoint-every``). ``check_limit`` refuses, in one line naming
the parameter, an output directory holding a search of other fixed values or of another parameter
or outcome, so that two searches never overwrite each other's runs or limit.json.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field

from . import ballistic
from .cases import ParameterError, get_case
from .sweep import Pool, check_record, read_json, refuse_difference, run_name, write_json

DEFAULT_TOL = 0.01
RETRIES = 2          # rounds tried again at other values when all of a round's runs failed
DEFAULT_FIT_FACTORS = (1.1, 1.2, 1.35, 1.5)   # extra runs at these multiples of the limit


@dataclass
class SearchState:
    """Where a search stands: every value run so far with its outcome (None: the run failed)."""
    outcomes: dict = field(default_factory=dict)
    lo: float = math.nan
    hi: float = math.nan
    rounds: int = 0
    widenings: int = 0
    monotone: bool = True
    converged: bool = False
    warnings: list = field(default_factory=list)

    @property
    def limit(self) -> float:
        return 0.5 * (self.lo + self.hi)


class SearchError(RuntimeError):
    """The search cannot go on (the message says why)."""


def _flip(outcomes: dict, true_above: bool) -> tuple[float, float, bool] | None:
    """(lo, hi, monotone) of the first flip among the decided outcomes, or None without one."""
    decided = sorted((v, o if true_above else not o) for v, o in outcomes.items() if o is not None)
    above = [v for v, o in decided if o]
    if not above:
        return None
    hi = above[0]
    below = [v for v, o in decided if not o and v < hi]
    if not below:
        return None
    monotone = not any(not o and v > hi for v, o in decided)
    return below[-1], hi, monotone


def _widened(lo: float, hi: float, upward: bool, bounds: tuple, param: str) -> tuple[float, float]:
    """The next bracket outward, twice as wide, kept inside the parameter's range ``bounds`` =
    (low, high, low_open, high_open), an open end approached but not run."""
    low, high, low_open, high_open = bounds
    width = 2.0 * (hi - lo)
    if upward:
        new = hi + width
        if high is not None and new >= high:
            if hi >= high or (high_open and hi >= high - 1e-9 * abs(high)):
                raise SearchError(f"{param}: no flip up to its upper bound {high:g}")
            new = hi + 0.75 * (high - hi) if high_open else high
        return hi, new
    new = lo - width
    if low is not None and new <= low:
        if lo <= low:
            raise SearchError(f"{param}: no flip down to its lower bound {low:g}")
        new = low + 0.25 * (lo - low) if low_open else low
    return new, lo


def search(evaluate, lo: float, hi: float, *, tol: float = DEFAULT_TOL, k: int = 1, max_widen: int = 4,
           true_above: bool = True, bounds: tuple = (None, None, False, False), param: str = "parameter",
           on_round=None) -> SearchState:
    """The threshold between lo and hi (module docstring). ``evaluate(values)`` returns an outcome
    (True, False or None for a failed run) per value; ``bounds``: the parameter's allowed range
    (low, high, low_open, high_open), None for an open-ended side; ``on_round(state)`` is called
    after each batch. A round whose runs all fail is tried again at other values inside the
    bracket (``RETRIES`` times)."""
    if not lo < hi:
        raise SearchError(f"--lo: must be below --hi, got {lo:g} and {hi:g}")
    state = SearchState()

    def run(values: list[float]) -> None:
        todo = [v for v in values if v not in state.outcomes]
        for v, o in zip(todo, evaluate(todo)):
            state.outcomes[v] = o

    def ends(a: float, b: float) -> None:
        run([a, b])
        for v in (a, b):
            if state.outcomes[v] is None:
                raise SearchError(f"{param}: the run at {v:g} failed, so the bracket cannot be checked")

    ends(lo, hi)
    state.lo, state.hi = lo, hi
    while _flip({v: state.outcomes[v] for v in (state.lo, state.hi)}, true_above) is None:
        if state.widenings >= max_widen:
            raise SearchError(f"{param}: outcome the same at every value tried from {min(state.outcomes):g} to "
                              f"{max(state.outcomes):g} (after {max_widen} widenings); give a wider bracket")
        state.widenings += 1
        upward = not (state.outcomes[state.lo] if true_above else not state.outcomes[state.lo])
        state.lo, state.hi = _widened(state.lo, state.hi, upward, bounds, param)
        ends(state.lo, state.hi)
        if on_round:
            on_round(state)
    _update(state, true_above)
    if on_round:
        on_round(state)
    retries = 0
    while not _narrow_enough(state, tol):
        before = (state.lo, state.hi)
        parts = k + 1 + retries  # after failed runs, other values: the same bracket cut finer
        run([v for j in range(1, parts) if (v := state.lo + (state.hi - state.lo) * j / parts)
             not in state.outcomes][:k])
        state.rounds += 1
        _update(state, true_above)
        if on_round:
            on_round(state)
        retries = retries + 1 if (state.lo, state.hi) == before else 0
        if retries > RETRIES:
            raise SearchError(f"{param}: every run inside [{state.lo:g}, {state.hi:g}] failed; see their error.txt")
    state.converged = True
    return state


def _narrow_enough(state: SearchState, tol: float) -> bool:
    return state.hi - state.lo <= tol * abs(state.limit)


def _update(state: SearchState, true_above: bool) -> None:
    lo, hi, monotone = _flip(state.outcomes, true_above)
    state.lo, state.hi = lo, hi
    if not monotone and state.monotone:
        state.monotone = False
        state.warnings.append("outcomes are not monotone in the parameter: a false outcome above a true one; "
                              "the bracket is the lowest flip")


def rounds_needed(lo: float, hi: float, tol: float, k: int) -> int:
    """Rounds of k-section that take [lo, hi] to a relative width tol (for the progress bar)."""
    mid = 0.5 * (lo + hi)
    if hi - lo <= tol * abs(mid) or mid == 0:
        return 0
    return max(0, math.ceil(math.log((hi - lo) / (tol * abs(mid))) / math.log(k + 1)))


def _residual(results: dict | None, key: str | None) -> float | None:
    if not results or key is None or results.get(key) is None:
        return None
    v = float(results[key])
    return v if math.isfinite(v) else None


def check_limit(case_name: str, out_dir: str, param: str, outcome: str, fixed: dict | None = None) -> None:
    """A search of ``param`` for ``outcome`` with these fixed values may write to out_dir:
    ParameterError (one line, naming the parameter) if its limit.json is of another search, or a run
    directory such a search writes (``param=VALUE``) holds a run of other fixed values."""
    case = get_case(case_name)
    fixed = dict(fixed or {})
    check_record(case, os.path.join(out_dir, "limit.json"), fixed, free={param},
                 expect={"param": param, "outcome": outcome})
    prefix = run_name({param: 0}).split("=")[0] + "="
    names = sorted(os.listdir(out_dir)) if os.path.isdir(out_dir) else []
    for name in names:
        if name.startswith(prefix) and "," not in name:
            asked = read_json(os.path.join(out_dir, name, "request.json"))
            if asked is not None:
                refuse_difference(case, fixed, asked, {param}, os.path.join(out_dir, name))


def find_limit(pool: Pool, param: str, lo: float, hi: float, outcome: str, fixed: dict | None = None, *,
               tol: float = DEFAULT_TOL, k: int | None = None, max_widen: int = 4, true_above: bool = True,
               residual: str | None = "residual_velocity", fit_factors=DEFAULT_FIT_FACTORS, figures: bool = True,
               warn=None) -> dict:
    """The threshold of summary key ``outcome`` in case parameter ``param`` (module docstring), run
    on ``pool``; returns what DIR/limit.json holds. ``k`` defaults to the pool's workers."""
    fixed = dict(fixed or {})
    case = get_case(pool.case_name)
    case.check_outcome(outcome)
    par = case.parameter(param)
    if par.type not in (int, float):
        raise ParameterError(f"--param: {param} is not a numeric parameter of case '{case.name}'")
    lo, hi = float(par.parse(lo)), float(par.parse(hi))
    case.resolve(fixed)
    if param in fixed:
        raise ParameterError(f"--set: {param} is the searched parameter (--param); do not set it")
    check_limit(case.name, pool.out_dir, param, outcome, fixed)
    k = int(k or pool.workers)
    if k < 1:
        raise ParameterError(f"--k: must be an integer >= 1, got {k}")
    started = time.perf_counter()
    records: dict[float, dict] = {}
    doc = {"case": case.name, "param": param, "outcome": outcome, "true_above": true_above, "tol": tol, "k": k,
           "set": fixed, "workers": pool.workers, "ranks_per_run": pool.ranks_per_run, "max_widen": max_widen,
           "checkpoint_every": str(pool.checkpoint_every) if pool.checkpoint_every is not None else None}
    path = os.path.join(pool.out_dir, "limit.json")

    def outcome_of(record: dict):
        if record["status"] != "done":
            return None
        results = record["results"] or {}
        if outcome not in results:
            flags = sorted(key for key, v in results.items() if isinstance(v, bool))
            raise ParameterError(f"--outcome: {outcome!r} is not a summary key of case '{case.name}' "
                                 f"(its true/false keys: {', '.join(flags) or 'none'})")
        value = results[outcome]
        if not isinstance(value, bool):
            raise ParameterError(f"--outcome: {outcome!r} of case '{case.name}' is not true/false (got {value!r})")
        return value

    def evaluate(values: list[float]) -> list:
        requests = [(run_name({param: _typed(par, v)}), {**fixed, param: _typed(par, v)}) for v in values]
        for v, record in zip(values, pool.run(requests)):
            records[v] = record
        return [outcome_of(records[v]) for v in values]

    def write(state: SearchState | None, final: bool = False) -> dict:
        runs = [_run_entry(v, records[v], outcome_of(records[v]), residual) for v in sorted(records)]
        doc.update(runs=runs, wall_seconds=time.perf_counter() - started, complete=final)
        if state is not None:
            doc.update(limit=state.limit, bracket=[state.lo, state.hi], rounds=state.rounds,
                       widenings=state.widenings, monotone=state.monotone, converged=state.converged,
                       warnings=list(state.warnings))
        fit_runs = [r for r in runs if r["outcome"] is (True if true_above else False)
                    and r["residual_velocity"] is not None]
        fit = ballistic.fit_recht_ipson([r["value"] for r in fit_runs], [r["residual_velocity"] for r in fit_runs])
        doc.pop("recht_ipson", None)
        if fit is not None:
            doc["recht_ipson"] = fit
        write_json(path, doc)
        return doc

    def on_round(state: SearchState) -> None:
        pool.grow_progress(len(records) + k * rounds_needed(state.lo, state.hi, tol, k) + len(fit_factors or ()))
        write(state)

    pool.start_progress(2 + k * rounds_needed(lo, hi, tol, k) + len(fit_factors or ()))
    try:
        state = search(evaluate, lo, hi, tol=tol, k=k, max_widen=max_widen, true_above=true_above,
                       bounds=(par.low, par.high, par.low_open, par.high_open), param=param, on_round=on_round)
        has_residual = any(_residual(r["results"], residual) is not None for r in records.values())
        if fit_factors and has_residual and true_above:
            values = [_within(par, state.limit * f) for f in fit_factors]
            state.outcomes.update(zip(values, evaluate(values)))
            _update(state, true_above)  # the bracket stays; a false outcome up there is a non-monotone one
        if warn is not None:
            for w in state.warnings:
                warn(w)
        doc = write(state, final=True)
    finally:
        pool.close_progress()
    if figures:
        from . import sweep_plots
        sweep_plots.limit_figures(doc, pool.out_dir, par.unit)
    return doc


def _typed(par, value: float):
    return int(round(value)) if par.type is int else float(value)


def _within(par, value: float) -> float:
    """value pulled inside the parameter's allowed range."""
    if par.high is not None and value >= par.high:
        value = par.high
    if par.low is not None and value <= par.low:
        value = par.low
    return value


def _run_entry(value: float, record: dict, outcome, residual: str | None) -> dict:
    return {"value": value, "parameters": record["parameters"], "outcome": outcome,
            "residual_velocity": _residual(record.get("results"), residual), "status": record["status"],
            "error": record.get("error"), "directory": record["directory"], "reused": record.get("reused", False),
            "resumed_from_step": record.get("resumed_from_step")}


def stderr_warning(message: str) -> None:
    print(f"sphimpact: warning: {message}", file=sys.stderr)
