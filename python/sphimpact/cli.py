"""Command line: ``python -m sphimpact list`` and
``python -m sphimpact run CASE [--config FILE.toml] [--set key=value ...] [--out DIR] [--quiet]``;
``python -m sphimpact run CASE --help`` lists the case's parameters (units, ranges, docs).

Parameters come from the case's defaults, then the TOML file of ``--config`` (top-level
``key = value`` lines), then ``--set`` (which wins). Bad input (unknown case or key, wrong type,
out-of-range value, in the file or on the command line; a missing or unparsable file) prints one
line naming the parameter and the allowed range, and exits with status 2; no traceback. A run that
goes unstable exits with status 3 and the diagnosis; results.h5 keeps every frame written before.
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
    return p, run


def _fail(message: str, status: int = EXIT_USAGE) -> int:
    print(f"sphimpact: error: {message}", file=sys.stderr)
    return status


def _value(v) -> str:
    """A value as --set and TOML spell it."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        short = f"{v:g}"
        return short if float(short) == v else repr(v)
    return str(v)


def describe_parameters(case) -> list[str]:
    """One line per parameter: name = default unit  (allowed range) doc."""
    lines = []
    for par in case.parameters:
        unit = f" {par.unit}" if par.unit else ""
        lines.append(f"    {par.name} = {_value(par.default)}{unit}  ({par.describe_range()}) {par.doc}")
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
            print("\n".join(describe_parameters(case)))
        return 0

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
    if args.case is None:
        return _fail("the following arguments are required: case")

    try:
        case = get_case(args.case)
        params = case.resolve(overrides_from(case, args.config, args.set))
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
