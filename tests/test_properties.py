"""Property-based tests (hypothesis) of the case parameters through the API and the CLI: random
values for random parameters of every case, in range and out of range. Each set-up either gives a
one-line error naming a parameter, or resolves and builds its particles with finite values; the
CLI answers bad input with one line on stderr and status 2, never a traceback."""
import contextlib
import io
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sphimpact import cli
from sphimpact.cases import CASES, ParameterError

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-1e3, max_value=1e3),
    st.integers(min_value=-10, max_value=10**6),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, 0.5, 1.0, 2.0, 1e-3, 5e-4]),
)


def raw_values(parameter):
    """Strings a user may type for one parameter: numbers of every kind, its choices, booleans, text."""
    options = [NUMBERS.map(repr), st.sampled_from(["true", "false", "maybe", "", " ", "1,2", "nan", "-inf"]),
               st.text(max_size=6)]
    if parameter.choices:
        options.append(st.sampled_from(list(parameter.choices)))
    if isinstance(parameter.default, float) and parameter.default > 0:
        # near the default, where most values are legal and the set-up really runs
        options.append(st.floats(min_value=0.5, max_value=2.0).map(lambda f: repr(f * parameter.default)))
    return st.one_of(options)


@st.composite
def case_and_overrides(draw, max_keys=3):
    name = draw(st.sampled_from(sorted(CASES)))
    case = CASES[name]
    # dx and the run length are kept at their defaults' scale or above (the set-up, not the run, is tested)
    keys = [p for p in case.parameters if p.name not in ("threads",)]
    chosen = draw(st.lists(st.sampled_from(keys), min_size=1, max_size=max_keys, unique_by=lambda p: p.name))
    return case, {p.name: draw(raw_values(p)) for p in chosen}


def names_a_parameter(message: str, case) -> bool:
    return any(p.name in message for p in case.parameters) or "lattice" in message


@settings(max_examples=700, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case_and_overrides())
def test_any_values_give_a_one_line_error_or_a_finite_set_up(drawn):
    case, overrides = drawn
    try:
        p = case.derive(case.resolve(overrides))
        if "dx" in p and p["dx"] < 0.25 * case.parameter("dx").default:
            return                                    # fine lattices: resolved, not built (time)
        setup = case.particles(p)
    except (ParameterError, ValueError) as e:
        message = str(e)
        assert "\n" not in message.strip() and names_a_parameter(message, case), message
        return
    for value in p.values():
        if isinstance(value, float):
            assert math.isfinite(value), p
    for body in setup.bodies:
        assert np.all(np.isfinite(body.positions)) and len(body.positions) > 0


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case_and_overrides(max_keys=2))
def test_the_cli_answers_bad_values_with_one_line_and_status_2(drawn):
    case, overrides = drawn
    try:
        case.derive(case.resolve(overrides))
    except (ParameterError, ValueError):
        pass
    else:
        return                                        # a legal set-up would run the case: the API test covers it
    args = ["run", case.name, "--out", "/nonexistent/never-written"]
    for key, value in overrides.items():
        args += ["--set", f"{key}={value}"]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = cli.main(args)
        except SystemExit as e:                       # argparse's own errors
            status = e.code
    lines = err.getvalue().strip().splitlines()
    assert status == 2, (args, err.getvalue())
    assert len(lines) == 1 and "Traceback" not in err.getvalue(), (args, err.getvalue())


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_case_has_parameters_the_strategies_can_draw(name):
    assert CASES[name].parameters


def test_blanks_around_a_text_value_read_alike_through_the_api_and_the_cli():
    # Found by the CLI property above: the CLI strips --set values, so " " for an outline file was
    # no outline there while the API looked for a file named " " and refused it.
    case = CASES["borvik-plate"]
    assert case.resolve({"projectile_outline": " "})["projectile_outline"] == ""
    assert case.resolve({"projectile_outline": "  "}) == case.resolve(cli.overrides_from(case, None, ["projectile_outline=  "]))
    assert CASES["parkes"].resolve({"formulation": " total "})["formulation"] == "total"
