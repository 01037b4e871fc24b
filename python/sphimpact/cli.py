"""Command line: ``python -m sphimpact list`` and
``python -m sphimpact run CASE [--set key=value ...] [--out DIR] [--quiet]``.

Bad input (unknown case or key, wrong type, out-of-range value) prints one line naming the
parameter and the allowed range, and exits with status 2; no traceback. A run that goes unstable
exits with status 3 and the diagnosis; results.h5 keeps every frame written before.
"""
from __future__ import annotations

import argparse
import os
import sys

EXIT_USAGE = 2
EXIT_UNSTABLE = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2 (argparse prints usage + message otherwise)
        print(f"sphimpact: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sphimpact", description="SPH for elastic-plastic solid dynamics and impact")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the cases and their parameters")
    run = sub.add_parser("run", help="run a case")
    run.add_argument("case")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="set a case parameter (repeatable)")
    run.add_argument("--out", default=None, help="output directory (default results/CASE)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _fail(message: str, status: int = EXIT_USAGE) -> int:
    print(f"sphimpact: error: {message}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    from .cases import CASES, ParameterError, get_case
    from ._core import InstabilityError

    if args.command == "list":
        for name in sorted(CASES):
            case = CASES[name]
            print(f"{name}: {case.description}")
            for par in case.parameters:
                unit = f" {par.unit}" if par.unit else ""
                print(f"    {par.name} = {par.default!r}{unit}  ({par.describe_range()}) {par.doc}")
        return 0

    try:
        case = get_case(args.case)
        overrides = {}
        for item in args.set:
            if "=" not in item:
                raise ParameterError(f"--set: expected KEY=VALUE, got {item!r}")
            key, value = item.split("=", 1)
            overrides[key.strip()] = value.strip()
        params = case.resolve(overrides)
    except ParameterError as e:
        return _fail(str(e))
    out = args.out or os.path.join("results", case.name)
    try:
        case.execute(params, out, args.quiet)
    except ParameterError as e:
        return _fail(str(e))
    except InstabilityError as e:
        return _fail(f"{e} (results so far in {os.path.join(out, 'results.h5')})", EXIT_UNSTABLE)
    except ValueError as e:  # a set-up value the core rejected (it names the parameter)
        return _fail(str(e))
    if not args.quiet:
        print(f"{case.name}: results in {out}/ (summary.json, results.h5, results.xdmf, *.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
