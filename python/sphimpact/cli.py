"""Command line: ``python -m sphimpact list`` and
``python -m sphimpact run CASE [--config FILE.toml] [--set key=value ...] [--out DIR] [--quiet]``;
``python -m sphimpact run CASE --help`` lists the case's parameters (units, ranges, docs);
``python -m sphimpact sweep CASE --vary KEY=V1,V2 ...`` runs a grid and ``python -m sphimpact limit
CASE --param KEY --lo A --hi B --outcome KEY`` finds a threshold, both on dask.distributed
(``sphimpact.sweep``, ``sphimpact.limit``; ``--ranks-per-run K`` each run on K MPI ranks).
``python -m sphimpact run CASE --ranks N`` starts mpirun itself (``sphimpact.launch``); started
by ``mpirun -n N`` a run is spread over the ranks (``sphimpact.distributed``), and ``--resume``
continues a checkpoint on any number of ranks.

Parameters come from the case's defaults, then the TOML file of ``--config`` (top-level
``key = value`` lines), then ``--set`` (which wins). Bad input (unknown case or key, wrong type,
out-of-range value, in the file or on the command line; a missing or unparsable file) prints one
line naming the parameter and the allowed range, and exits with status 2; no traceback. A run that
goes unstable exits with status 3 and the diagnosis; results.h5 keeps every frame written before.
A threshold search that cannot go on (no flip within the widened bracket) exits with status 4.
"""
from __future__ import annotations

import argparse
import os
import sys

EXIT_USAGE = 2
EXIT_UNSTABLE = 3
EXIT_SEARCH = 4     # a threshold search that cannot go on (no flip found, every run in the bracket failed)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2 (argparse prints usage + message otherwise)
        print(f"sphimpact: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def _parser() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    p = _Parser(prog="sphimpact", description="SPH for elastic-plastic solid dynamics and impact")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the cases and their parameters")
    # Help by hand: with a case named, it lists that case's parameters after the options.
    run = sub.add_parser("run", help="run a case", add_help=False,
                         description="Run a case. Parameters: the case's defaults, then --config, then --set.")
    run.add_argument("case", nargs="?", help="the case (see `sphimpact list`)")
    run.add_argument("-h", "--help", action="store_true", help="show this help and the case's parameters")
    run.add_argument("--config", metavar="FILE.toml", default=None,
                     help="case parameters from a TOML file (top-level key = value); --set wins over it")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="set a case parameter (repeatable)")
    run.add_argument("--out", default=None, help="output directory (default results/CASE)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--checkpoint-every", metavar="N|TIME", default=None,
                     help="write OUT/checkpoint.h5 every N time steps or every TIME of wall time (30s, 5min, "
                          "2h), atomically; removed when the run completes")
    run.add_argument("--resume", metavar="DIR", default=None,
                     help="continue the run in DIR from its checkpoint.h5 (its case and parameters), "
                          "appending to its results.h5; on any number of ranks, whatever it was written on")
    run.add_argument("--ranks", metavar="N", default=None,
                     help="run on N MPI ranks of this machine (starts mpirun -n N; an integer >= 1, 1: serial "
                          "in this process); results are a serial run's bit for bit")
    sw = sub.add_parser("sweep", help="run a grid of parameter values on dask.distributed",
                        description="Run CASE at every combination of the --vary values, each run in its own "
                                    "directory under --out; DIR/sweep.json lists them. A sweep started again "
                                    "reuses the runs that finished and continues unfinished ones from their "
                                    "checkpoints (--checkpoint-every).")
    sw.add_argument("case", help="the case (see `sphimpact list`)")
    sw.add_argument("--vary", action="append", default=[], required=True, metavar="KEY=V1,V2,...",
                    help="a parameter and its values (or KEY=START:STOP:COUNT); repeatable: the grid of all")
    lim = sub.add_parser("limit", help="the threshold of a true/false summary key (e.g. a ballistic limit)",
                         description="The value of --param at which the summary key --outcome flips from false "
                                     "to true, by bisection or k-section (k runs a round), the bracket widened "
                                     "if it does not straddle; DIR/limit.json, with a Recht-Ipson fit where the "
                                     "runs report a residual velocity.")
    lim.add_argument("case", help="the case (see `sphimpact list`)")
    lim.add_argument("--param", required=True, help="the numeric case parameter searched (e.g. v_impact)")
    lim.add_argument("--lo", required=True, type=float, help="the bracket's low end")
    lim.add_argument("--hi", required=True, type=float, help="the bracket's high end")
    lim.add_argument("--outcome", required=True, help="the true/false summary key (e.g. perforated)")
    lim.add_argument("--tol", type=float, default=0.01,
                     help="stop when the bracket is at most TOL times its midpoint (default 0.01)")
    lim.add_argument("--k", type=int, default=None,
                     help="runs per round (1: bisection; default: the workers)")
    lim.add_argument("--max-widen", type=int, default=4, help="bracket widenings allowed (default 4)")
    lim.add_argument("--true-below", action="store_true",
                     help="the outcome is true below the threshold (default: true above)")
    lim.add_argument("--residual", default="residual_velocity",
                     help="the summary key of the residual velocity, m/s (default residual_velocity; "
                          "'none': no Recht-Ipson fit)")
    lim.add_argument("--fit-points", type=int, default=4,
                     help="extra runs above the limit for the Recht-Ipson fit (default 4, at 1.1-1.5 x the limit)")
    for q in (sw, lim):
        q.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="a case parameter held for every run (repeatable)")
        q.add_argument("--config", metavar="FILE.toml", default=None, help="case parameters from a TOML file")
        q.add_argument("--out", default=None, help="output directory (default results/CASE-sweep or -limit)")
        q.add_argument("--workers", type=int, default=None,
                       help="worker processes of the LocalCluster started here (default: the cores)")
        q.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on the dask.distributed cluster at ADDRESS instead (tcp://host:8786)")
        q.add_argument("--threads-per-worker", type=int, default=None,
                       help="OpenMP threads per run, shared among its ranks (default: a machine's cores / its workers)")
        q.add_argument("--ranks-per-run", metavar="K", default="1",
                       help="each run on K MPI ranks of its worker's machine (mpirun -n K; an integer >= 1, default 1; "
                            "the workers default to the cores / K); results are the serial runs' bit for bit")
        q.add_argument("--quiet", action="store_true", help="no progress bar")
        q.add_argument("--checkpoint-every", metavar="N|TIME", default=None,
                       help="each run writes RUN_DIR/checkpoint.h5 every N time steps or every TIME of wall time "
                            "(30s, 5min, 2h); the same command started again continues an unfinished run from it")
    return p, run


def _fail(message: str, status: int = EXIT_USAGE) -> int:
    from . import distributed
    if distributed.active() is not None:  # one of several ranks: one line naming it, every rank stopped
        distributed.fail(message, status)
    print(f"sphimpact: error: {message}", file=sys.stderr)
    return status


def describe_parameters(case) -> list[str]:
    """One line per parameter: name = default unit  (allowed range) doc."""
    from .cases.common.base import spelled
    lines = []
    for par in case.parameters:
        unit = f" {par.unit}" if par.unit else ""
        lines.append(f"    {par.name} = {spelled(par.default)}{unit}  ({par.describe_range()}) {par.doc}")
    return lines


def load_config(path: str) -> dict:
    """The top-level key = value pairs of a TOML file; ParameterError (one line) if it cannot be
    read or parsed, or a value is a table or an array."""
    import tomllib
    from .cases import ParameterError
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise ParameterError(f"--config: cannot read {path}: {e.strerror or e}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ParameterError(f"--config: {path} is not valid TOML: {e}") from None
    for key, value in data.items():
        if isinstance(value, (dict, list)):
            raise ParameterError(f"{key}: expected a single value (in {path}), got a TOML "
                                 f"{'table' if isinstance(value, dict) else 'array'}")
    return data


def overrides_from(case, config: str | None, sets: list[str]) -> dict:
    """The parameters set by --config and --set (--set wins), checked against the case."""
    from .cases import ParameterError
    given = {}
    for item in sets:
        if "=" not in item:
            raise ParameterError(f"--set: expected KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        given[key.strip()] = value.strip()
    if config is None:
        return given
    from_file = load_config(config)
    try:  # the file's own keys and values first, so the message can name the file
        case.resolve({k: v for k, v in from_file.items() if k not in given})
    except ParameterError as e:
        raise ParameterError(f"{e} (in {config})") from None
    return {**from_file, **given}


def main(argv: list[str] | None = None) -> int:
    parser, run_parser = _parser()
    args = parser.parse_args(argv)
    from .cases import CASES, ParameterError, get_case
    from ._core import InstabilityError

    if args.command == "list":
        for name in sorted(CASES):
            case = CASES[name]
            print(f"{name}: {case.description}")
            if case.outcomes:
                print(f"    outcomes (for `sphimpact limit --outcome`): {', '.join(case.outcomes)}")
            print("\n".join(describe_parameters(case)))
        return 0

    if args.command in ("sweep", "limit"):
        return _many_runs(args)

    if args.help:
        if args.case is None:
            run_parser.print_help()
            print(f"\ncases: {', '.join(sorted(CASES))}")
            return 0
        try:
            case = get_case(args.case)
        except ParameterError as e:
            return _fail(str(e))
        run_parser.print_help()
        print(f"\n{case.name}: {case.description}\nparameters (--set KEY=VALUE or KEY = VALUE in --config; "
              "default, unit, allowed range):")
        print("\n".join(describe_parameters(case)))
        return 0
    if args.ranks is not None:
        return _start_ranks(args)
    from . import distributed
    if distributed.launched_ranks() > 1:
        return _run_on_ranks(args)
    return _run(args)


def _start_ranks(args) -> int:
    """``run CASE --ranks N``: mpirun -n N started here on the other arguments (N = 1: this process,
    serially); mpirun's exit status."""
    from . import distributed, launch
    from .cases import ParameterError
    try:
        ranks = launch.parse_ranks(args.ranks)
        if distributed.launched():
            message = "--ranks: not inside a run mpirun started already (give mpirun -n N or --ranks N, not both)"
            return _fail(message) if distributed.launched_rank() == 0 else EXIT_USAGE  # (one line, rank 0's)
        if ranks == 1:
            return _run(args)
        launch.mpirun_path()
        _the_run(args)  # bad arguments: one line from here, before any rank starts
    except (ParameterError, ValueError) as e:
        return _fail(str(e))
    return launch.run(ranks, _run_arguments(args))


def _run_arguments(args) -> list[str]:
    """``run``'s arguments again from what was parsed (--ranks left out), for the ranks."""
    out = ["run"] + ([args.case] if args.case is not None else [])
    for option in ("config", "out", "checkpoint_every", "resume"):
        if getattr(args, option) is not None:
            out += [f"--{option.replace('_', '-')}", getattr(args, option)]
    for item in args.set:
        out += ["--set", item]
    return out + (["--quiet"] if args.quiet else [])


def _run_on_ranks(args) -> int:
    """``mpirun -n N python -m sphimpact run ...``: the same run on every rank, distributed by the
    core (``sphimpact.distributed``). Rank 0 writes the output directory, progress and messages; the
    others write theirs to a scratch directory removed at the end (the same files, unread), so that
    every rank goes through the same collective calls. An error on any rank stops every rank."""
    import shutil
    import tempfile
    from . import distributed
    try:
        comm = distributed.activate()
    except RuntimeError as e:
        return _fail(str(e))
    scratch = None
    if comm.Get_rank() != 0:
        scratch = tempfile.mkdtemp(prefix=f"sphimpact-rank{comm.Get_rank()}-")
        args.quiet = True
        # A resumed run: the others append to a copy of results.h5 as the checkpoint left it, made
        # before rank 0 cuts the file back (the barrier below).
        if args.resume is not None and os.path.isfile(os.path.join(args.resume, "results.h5")):
            shutil.copyfile(os.path.join(args.resume, "results.h5"), os.path.join(scratch, "results.h5"))
    if args.resume is not None:
        comm.Barrier()
    try:
        return _run(args, scratch)
    except Exception as e:  # noqa: BLE001 - any error on one rank must stop all of them
        return _fail(f"{type(e).__name__}: {e}")
    finally:
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
        distributed.deactivate()


def _the_run(args):
    """(case, parameters, output directory, Restart or None) of ``run``'s arguments; ParameterError
    or ValueError (one line) for bad ones."""
    from . import checkpoint as ck
    from .cases import ParameterError, get_case
    every = ck.parse_interval(args.checkpoint_every) if args.checkpoint_every is not None else None
    if args.resume is not None:
        return _resumed_run(args, every)
    if args.case is None:
        raise ParameterError("the following arguments are required: case")
    case = get_case(args.case)
    params = case.resolve(overrides_from(case, args.config, args.set))
    return case, params, args.out or os.path.join("results", case.name), ck.Restart(every=every) if every else None


def _run(args, scratch: str | None = None) -> int:
    """``sphimpact run``: one case, to its output directory (on a rank other than 0: to ``scratch``)."""
    from .cases import ParameterError
    from ._core import InstabilityError
    try:
        case, params, out, restart = _the_run(args)
    except (ParameterError, ValueError) as e:
        return _fail(str(e))
    shown, out = out, scratch or out  # (messages name the run's directory, rank 0's)
    try:
        case.execute(params, out, args.quiet, restart=restart)
    except ParameterError as e:
        return _fail(str(e))
    except InstabilityError as e:
        return _fail(f"{e} (results so far in {os.path.join(shown, 'results.h5')})", EXIT_UNSTABLE)
    except ValueError as e:  # a set-up value the core rejected (it names the parameter)
        return _fail(str(e))
    if not args.quiet:
        print(f"{case.name}: results in {out}/ (summary.json, results.h5, results.xdmf, *.png)")
    return 0


def _resumed_run(args, every):
    """``run --resume DIR``: the case, parameters, directory and Restart of the checkpointed run."""
    from . import checkpoint as ck
    from .cases import ParameterError, get_case
    if args.set or args.config:
        raise ParameterError("--resume: the run keeps its parameters; --set and --config are not allowed with it")
    if args.out is not None and os.path.abspath(args.out) != os.path.abspath(args.resume):
        raise ParameterError("--out: a resumed run writes to its own directory (--resume DIR)")
    path = os.path.join(args.resume, ck.FILE_NAME)
    run = ck.read_run(path)
    case = get_case(run["case"])
    if args.case is not None and args.case != case.name:
        raise ParameterError(f"case: the checkpoint in {args.resume} is of case {case.name!r}, not {args.case!r}")
    params = case.resolve(run["params"])
    if every is None and run.get("every"):
        every = ck.parse_interval(run["every"])  # checkpoints go on as the run was started
    return case, params, args.resume, ck.Restart(every=every, resume=path)


def _many_runs(args) -> int:
    """``sweep`` and ``limit``: options checked (one line, status 2), then the runs on the pool."""
    from .cases import ParameterError, get_case
    from . import launch, limit as lm, sweep as sw
    try:
        case = get_case(args.case)
        fixed = {k: case.parameter(k).parse(v) for k, v in overrides_from(case, args.config, args.set).items()}
        for name in ("workers", "threads_per_worker"):
            value = getattr(args, name)
            if value is not None and value < 1:
                raise ParameterError(f"--{name.replace('_', '-')}: must be an integer >= 1, got {value}")
        ranks_per_run = launch.parse_ranks(args.ranks_per_run, "--ranks-per-run")
        if ranks_per_run > 1:
            launch.mpirun_path("--ranks-per-run")
        if args.workers is not None and args.scheduler:
            raise ParameterError("--workers: not with --scheduler (the cluster has its own workers)")
        if args.command == "sweep":
            varied = dict(sw.parse_values(case, spec) for spec in args.vary)
            clash = sorted(set(varied) & set(fixed))
            if clash:
                raise ParameterError(f"--vary: {clash[0]} is also given by --set/--config")
        else:
            case.check_outcome(args.outcome)  # before the pool starts: a typo costs no run
            if not (0 < args.tol < 1):
                raise ParameterError(f"--tol: must be in (0, 1), got {args.tol:g}")
            if args.k is not None and args.k < 1:
                raise ParameterError(f"--k: must be an integer >= 1, got {args.k}")
            if args.max_widen < 0:
                raise ParameterError(f"--max-widen: must be an integer >= 0, got {args.max_widen}")
            if args.fit_points < 0:
                raise ParameterError(f"--fit-points: must be an integer >= 0, got {args.fit_points}")
            if not args.lo < args.hi:
                raise ParameterError(f"--lo: must be below --hi, got {args.lo:g} and {args.hi:g}")
            for end in ("lo", "hi"):
                try:
                    case.parameter(args.param).parse(getattr(args, end))
                except ParameterError as e:
                    raise ParameterError(f"--{end}: {e}") from None
        every = sw.checkpoint_interval(args.checkpoint_every)
        out = args.out or os.path.join("results", f"{case.name}-{args.command}")
        # Before the pool starts: another search's runs in --out cost no cluster start.
        if args.command == "sweep":
            sw.check_sweep(case.name, out, varied, fixed)
        else:
            lm.check_limit(case.name, out, args.param, args.outcome, fixed)
        with sw.open_pool(case.name, out, workers=args.workers, scheduler=args.scheduler,
                          threads=args.threads_per_worker, progress=not args.quiet, checkpoint_every=every,
                          ranks_per_run=ranks_per_run) as pool:
            if args.command == "sweep":
                doc = sw.sweep(pool, varied, fixed)
                done = len(doc["runs"]) - doc["failed"]
                if not args.quiet:
                    print(f"{case.name}: {done} of {len(doc['runs'])} runs done ({doc['failed']} failed); "
                          f"{out}/sweep.json")
                return 0
            residual = None if args.residual.lower() == "none" else args.residual
            factors = lm.DEFAULT_FIT_FACTORS[:args.fit_points] if args.fit_points <= len(lm.DEFAULT_FIT_FACTORS) \
                else tuple(1.0 + 0.5 * (j + 1) / args.fit_points for j in range(args.fit_points))
            doc = lm.find_limit(pool, args.param, args.lo, args.hi, args.outcome, fixed, tol=args.tol, k=args.k,
                                max_widen=args.max_widen, true_above=not args.true_below, residual=residual,
                                fit_factors=factors, warn=lm.stderr_warning)
    except ParameterError as e:
        return _fail(str(e))
    except lm.SearchError as e:
        return _fail(str(e), EXIT_SEARCH)
    if not args.quiet:
        fit = doc.get("recht_ipson")
        extra = f"; Recht-Ipson v_bl = {fit['v_bl']:.5g} (a = {fit['a']:.3g}, p = {fit['p']:.3g})" if fit else ""
        print(f"{case.name}: {args.param} limit {doc['limit']:.5g} in [{doc['bracket'][0]:.5g}, "
              f"{doc['bracket'][1]:.5g}] after {len(doc['runs'])} runs{extra}; {out}/limit.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
