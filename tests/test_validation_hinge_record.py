"""Slow validation of the elastic-plastic regime (``make validate``): where SPH and the fibre beam
model put the hinges of ``parkes-steel``, read from the residual record (cases/hinge_record.py).

The runs end at 1 ms (about 2.6 t1): the travelling phase and the root hinge's formation are over
by then, and the interior record does not change after it (the full default run leaves the same
arrest_position; docs/validation.md, section Elastic-plastic regime)."""
import pytest

from sphimpact.cases import get_case

pytestmark = pytest.mark.validate

SHORT = {"t_end": 0.001, "series": 100, "frames": 1}
_runs = {}


def run(tmp_path_factory, case="parkes-steel", **over):
    key = (case,) + tuple(sorted(over.items()))
    if key not in _runs:
        out = tmp_path_factory.mktemp(case)
        s = get_case(case).run({**SHORT, **over} if case != "parkes-beam" else over, str(out))["results"]
        _runs[key] = s
        t1 = s["hinge_arrival_time_theory"]
        print(f"{case} {over}: arrest {s['arrest_position']} (beam {s.get('arrest_position_beam')}), root hinge "
              f"{s['root_hinge_time'] / t1:.3f} t1 (beam {s.get('root_hinge_time_beam', float('nan')) / t1:.3f}), "
              f"{s['wall_seconds']:.0f} s")
    return _runs[key]


def beam(tmp_path_factory, **over):
    return run(tmp_path_factory, "parkes-beam", preset="parkes-steel", t_end=0.001, series=100, frames=1, **over)


@pytest.mark.parametrize("spread", ["axis", "section"])
@pytest.mark.parametrize("dx", [0.001, 0.0005])
def test_steel_root_hinge_forms_when_the_beam_models_does(tmp_path_factory, dx, spread):
    # The figures: docs/validation.md, section Elastic-plastic regime.
    s = run(tmp_path_factory, dx=dx, striker_spread=spread)
    assert s["root_hinge_time"] == pytest.approx(s["root_hinge_time_beam"], rel=0.15)
    assert s["root_hinge_time"] > 1.5 * s["hinge_arrival_time_theory"]   # elastic waves delay it


@pytest.mark.parametrize("spread", ["axis", "section"])
def test_steel_root_hinge_time_converges(tmp_path_factory, spread):
    coarse, fine = (run(tmp_path_factory, dx=dx, striker_spread=spread) for dx in (0.001, 0.0005))
    assert fine["root_hinge_time"] == pytest.approx(coarse["root_hinge_time"], rel=0.05)


@pytest.mark.parametrize("spread, near", [("axis", 0.5), ("section", 0.34)])
def test_steel_arrest_is_converged_and_where_the_beam_with_the_same_striker_puts_it(tmp_path_factory, spread,
                                                                                    near):
    # The beam reference of an SPH run carries the SPH striker's rotary inertia (like for like): with
    # the axis striker (the default, nearly a point mass) both near mid-span, with G over the tip's
    # depth both near a third of the span.
    coarse, fine = (run(tmp_path_factory, dx=dx, striker_spread=spread) for dx in (0.001, 0.0005))
    assert coarse["arrest_position"] is not None and fine["arrest_position"] is not None
    assert abs(fine["arrest_position"] - coarse["arrest_position"]) < 0.05
    for s in (coarse, fine):
        assert abs(s["arrest_position"] - s["arrest_position_beam"]) < 0.1
        assert abs(s["arrest_position"] - near) < 0.05


def test_beam_arrest_is_robust_to_the_beams_own_assumptions(tmp_path_factory):
    # Elements, fibres, the shear law and stiffness, rotary inertia: the point-mass beam's kink stays
    # near mid-span, so it is not an artefact of the beam's discretisation.
    base = beam(tmp_path_factory)
    assert 0.45 < base["arrest_position"] < 0.55
    for over in ({"elements": 100}, {"elements": 400}, {"fibres": 40}, {"plastic_shear": False},
                 {"shear_factor": 100.0}, {"rotary_inertia_factor": 0.1}, {"rotary_inertia_factor": 10.0}):
        s = beam(tmp_path_factory, **over)
        assert abs(s["arrest_position"] - base["arrest_position"]) < 0.05, over
        assert s["root_hinge_time"] == pytest.approx(base["root_hinge_time"], rel=0.05), over


def test_beam_arrest_moves_with_the_strikers_rotary_inertia(tmp_path_factory):
    # The point mass of Parkes' theory against the lumped SPH striker's rotary inertia (G spread over
    # the tip's H/5 x H at H/dx = 10: 8.5e-6 kg m^2): the kink moves from mid-span to about a third of
    # the span, while the root hinge's time stays.
    point, spread = beam(tmp_path_factory), beam(tmp_path_factory, striker_rotary_inertia=8.5e-6)
    assert spread["arrest_position"] < point["arrest_position"] - 0.1
    assert spread["root_hinge_time"] == pytest.approx(point["root_hinge_time"], rel=0.05)


def test_heavier_striker_root_hinge_forms_when_the_beam_models_does(tmp_path_factory):
    # parkes with G = 0.2 kg at 3 m/s (mass ratio 7.4, the same energy).
    s = run(tmp_path_factory, "parkes", G=0.2, V0=3.0)
    assert s["root_hinge_time"] == pytest.approx(s["root_hinge_time_beam"], rel=0.15)
