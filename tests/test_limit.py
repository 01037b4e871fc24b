"""The threshold search's logic (sphimpact.limit.search) on outcomes whose threshold is known."""
import math

import pytest

from sphimpact import limit as lm


def counted(threshold, true_above=True, flips=()):
    """An evaluate() with a known threshold (outcomes flipped at the values in ``flips``) that
    records every batch it is given."""
    batches = []

    def evaluate(values):
        batches.append(list(values))
        out = []
        for v in values:
            o = v >= threshold
            if any(abs(v - f) < 1e-12 for f in flips):
                o = not o
            out.append(o if true_above else not o)
        return out
    return evaluate, batches


@pytest.mark.parametrize("k", [1, 2, 3])
def test_k_section_brackets_the_threshold_to_the_tolerance(k):
    evaluate, batches = counted(173.2)
    s = lm.search(evaluate, 100.0, 300.0, tol=0.005, k=k)
    assert s.converged and s.monotone and s.widenings == 0
    assert s.lo < 173.2 <= s.hi
    assert s.hi - s.lo <= 0.005 * s.limit
    assert abs(s.limit - 173.2) <= 0.0025 * s.limit
    assert all(len(b) == k for b in batches[1:])          # k runs a round, both ends first
    assert s.rounds == lm.rounds_needed(100.0, 300.0, 0.005, k) or s.rounds == lm.rounds_needed(
        100.0, 300.0, 0.005, k) - 1


def test_more_runs_a_round_take_fewer_rounds():
    rounds = [lm.search(counted(173.2)[0], 100.0, 300.0, tol=0.001, k=k).rounds for k in (1, 2, 4)]
    assert rounds[0] > rounds[1] > rounds[2]


@pytest.mark.parametrize("threshold, lo, hi", [(700.0, 100.0, 200.0), (30.0, 100.0, 200.0)])
def test_bracket_widens_to_straddle(threshold, lo, hi):
    s = lm.search(counted(threshold)[0], lo, hi, tol=0.01, k=2, bounds=(0.0, None, True, False))
    assert s.widenings >= 1
    assert s.lo < threshold <= s.hi
    assert s.lo > 0.0


def test_widening_stops_at_the_parameter_bound_and_after_max_widen():
    with pytest.raises(lm.SearchError, match="v: outcome the same"):
        lm.search(counted(1e9)[0], 100.0, 200.0, max_widen=3, param="v")
    with pytest.raises(lm.SearchError, match="upper bound 1"):
        lm.search(counted(1e9)[0], 0.2, 0.5, bounds=(0.0, 1.0, False, False), max_widen=10)
    with pytest.raises(lm.SearchError, match="upper bound 1"):  # open: approached, never run at 1
        lm.search(counted(1e9)[0], 0.2, 0.5, bounds=(0.0, 1.0, False, True), max_widen=100)


def test_outcome_true_below():
    s = lm.search(counted(0.37, true_above=False)[0], 0.1, 0.9, tol=0.01, k=1, true_above=False)
    assert s.lo < 0.37 <= s.hi


def test_non_monotone_outcomes_are_reported_and_the_lowest_flip_kept():
    # a false outcome at 250 above the true ones from 173.2: the search runs 100, 300, 166.7, 233.3
    # (k = 2) and then inside [166.7, 233.3]; 250 is not run, so it is given at the start.
    evaluate, _ = counted(173.2, flips=(300.0,))
    s = lm.search(lambda vs: evaluate(vs), 100.0, 400.0, tol=0.01, k=2)
    assert not s.monotone and s.warnings
    assert s.lo < 173.2 <= s.hi


def test_failed_runs_count_as_neither():
    def evaluate(values):
        return [None if 160 < v < 170 else v >= 173.2 for v in values]
    s = lm.search(evaluate, 100.0, 300.0, tol=0.01, k=1)  # the midpoints 162.5 and 168.75 fail
    assert s.lo < 173.2 <= s.hi
    assert any(o is None for o in s.outcomes.values())
    with pytest.raises(lm.SearchError, match="failed"):
        lm.search(lambda vs: [None for _ in vs], 100.0, 300.0)
    with pytest.raises(lm.SearchError, match="failed"):  # every run inside the bracket fails
        lm.search(lambda vs: [None if 100 < v < 300 else v >= 200 for v in vs], 100.0, 300.0)


def test_rounds_needed():
    assert lm.rounds_needed(100.0, 300.0, 0.01, 1) == math.ceil(math.log2(200 / 2.0))
    assert lm.rounds_needed(100.0, 101.0, 0.05, 1) == 0
