"""One source for every name: the solver options, kernels and failure criteria the C++ core exports
are what the Python tables, the Simulation's keywords, the case parameters, the CLI and
docs/options.md hold. Every test loops over the core's own tables, so a row added in C++ is checked
here without an edit (and fails here if it does not reach every place)."""
import inspect
import os
import sys

import pytest

import sphimpact as si
from sphimpact import _core, cli, fracture, kernels, names, solver
from sphimpact.cases import CASES
from sphimpact.cases.common import base

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
CORE_OPTIONS = _core.option_table()


def sph_cases():
    """The cases built on the SPH solver: those that offer any solver option (parkes-beam, the
    fibre-beam model, offers none)."""
    keys = {o["name"] for o in CORE_OPTIONS if o["case_parameter"]}
    return [c for c in CASES.values() if keys & {p.name for p in c.parameters}]


def test_python_tables_are_the_cores():
    assert solver._OPTION_NAMES == tuple(o["name"] for o in CORE_OPTIONS)
    assert base.SOLVER_OPTION_KEYS == tuple(o["name"] for o in CORE_OPTIONS if o["case_parameter"])
    assert kernels.KERNEL_NAMES == tuple(k["name"] for k in _core.kernel_table())
    assert fracture.CRITERIA == tuple(c["name"] for c in _core.failure_criterion_table())
    # The solver entries of NUMERICAL_PARAMETERS carry the core's default, range, choices, unit and doc.
    by_name = {p.name: p for p in base.NUMERICAL_PARAMETERS}
    for o in CORE_OPTIONS:
        if not o["case_parameter"]:
            assert o["name"] not in by_name
            continue
        p = by_name[o["name"]]
        assert (p.default, type(p.default).__name__) == (o["default"], o["type"]), o["name"]
        assert (p.low, p.high, p.low_open, p.high_open, p.choices) == \
            (o["low"], o["high"], o["low_open"], o["high_open"], o["choices"]), o["name"]
        assert (p.unit, p.doc) == (o["unit"], o["doc"])
    # What is left is the run's own, not the solver's.
    assert set(by_name) - set(base.SOLVER_OPTION_KEYS) == {"threads", "frames"}


def test_the_defaults_are_a_default_constructed_options():
    opts = _core.SolverOptions()
    for o in CORE_OPTIONS:
        assert getattr(opts, o["name"]) == o["default"], o["name"]
    assert (opts.formulation, opts.plane) == ("total", "strain")  # what a Simulation gets unless told
    assert base.Setup().plane == opts.plane  # the case template's Setup agrees


@pytest.mark.parametrize("option", [o["name"] for o in CORE_OPTIONS])
def test_every_option_is_a_simulation_keyword_and_refused_outside_its_range(option):
    o = names.option(option)
    value = 0.01 if o.required else o.default
    sim = si.Simulation(dim=2, **{"spacing": 0.01, option: value})
    assert getattr(sim.options, option) == value
    if o.choices:
        with pytest.raises(ValueError, match=f"^{option} must be one of {', '.join(o.choices)}, got 'bogus'$"):
            si.Simulation(dim=2, **{"spacing": 0.01, option: "bogus"})
    elif o.low is not None:
        bad = o.low if o.low_open else o.low - 1
        with pytest.raises(ValueError, match=f"^{option} must be .*, got ") as e:
            si.Simulation(dim=2, **{"spacing": 0.01, option: o.type(bad)})
        assert "\n" not in str(e.value)
    assert f"    {option} " in si.Simulation.__doc__  # the docstring lists it


def test_every_case_option_is_in_every_sph_case_and_its_help():
    cases = sph_cases()
    assert len(cases) >= 12
    for case in cases:
        help_lines = cli.describe_parameters(case)
        for o in names.OPTIONS:
            if not o.case_parameter:
                continue  # set by the case's own set-up (a case may name a parameter of its own so: plane)
            assert any(p.name == o.name for p in case.parameters), (case.name, o.name)
            line = next(x for x in help_lines if x.startswith(f"    {o.name} = "))
            assert o.doc in line and base.option_parameter(o).describe_range() in line


def test_run_help_and_list_show_every_kernel(capsys):
    assert cli.main(["run", "oscillating-plate", "--help"]) == 0
    help_text = capsys.readouterr().out
    assert cli.main(["list"]) == 0
    listing = capsys.readouterr().out
    choices = "one of " + ", ".join(k.name for k in names.KERNELS)
    assert f"    kernel = cubic_spline  ({choices}) smoothing kernel" in help_text
    assert listing.count(f"({choices})") == len(sph_cases())


@pytest.mark.parametrize("kernel", [k["name"] for k in _core.kernel_table()])
def test_every_kernel_runs_and_is_evaluated_by_name(kernel, rubber):
    info = next(k for k in names.KERNELS if k.name == kernel)
    assert kernels.kernel(kernel, 2).support == info.support
    sim = si.Simulation(dim=2, spacing=0.01, kernel=kernel)
    sim.add_body("b", si.lattice.rectangle(0, 0.06, 0, 0.06, 0.01), rubber)
    sim.step(2)
    assert sim.options.kernel == kernel and sim.step_count == 2
    assert base.option_parameter(names.option("kernel")).parse(kernel) == kernel  # a case takes it


@pytest.mark.parametrize("criterion", [c["name"] for c in _core.failure_criterion_table()])
def test_every_criterion_and_its_parameters_are_keywords_of_failure_criterion(criterion):
    keywords = set(inspect.signature(fracture.FailureCriterion).parameters)
    info = next(c for c in names.FAILURE_CRITERIA if c.name == criterion)
    assert set(info.parameters) <= keywords
    assert {q.name for q in names.FAILURE_PARAMETERS} <= keywords | {"criterion"}
    values = {q: 0.5 for q in info.parameters if q != "bond_ends"}
    if "erosion_sound_speed_ratio" in values:  # a ratio above 1
        values["erosion_sound_speed_ratio"] = 2.0
    if "bond_ends" in info.parameters:
        values["bond_ends"] = "max"
    f = fracture.FailureCriterion(criterion, **values)
    assert f.criterion == criterion
    for q, v in values.items():
        assert getattr(f, q) == v


def test_options_doc_is_generated_from_the_tables():
    sys.path.insert(0, os.path.join(ROOT, "docs"))
    try:
        import options_table
    finally:
        sys.path.pop(0)
    text = options_table.markdown()
    for o in names.OPTIONS:
        assert f"| `{o.name}` |" in text
    for k in names.KERNELS + names.FAILURE_CRITERIA:
        assert f"| `{k.name}` |" in text
    assert options_table.main(["--check"]) == 0, "docs/options.md is stale: run python docs/options_table.py"
