"""The control-variate P(goal) (physics/control_variate.py) against plain Monte Carlo,
its interval, its pieces against the kernels', and the forgiving search's draws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics import control_variate as cv
from physics.chance import CATEGORIES, evaluate
from physics.core import kernels
from physics.core import layout as L
from physics.player import load_player
from physics.scenario import load
from physics.solvers import solve

DEFAULT = load("four-man")
ACADEMY = load_player("academy")
REFERENCE_COPIES = 8_000


@pytest.fixture(scope="module")
def situations():
    """(scenario, kick, plain reference) for four situations: the default (wall that
    jumps, the league keeper), a side wind, no keeper, and no wall. The kick is the
    academy player's needle kick; the reference 12,000 plain copies."""
    out = []
    for name, s in (
        ("four-man", DEFAULT),
        ("wind", DEFAULT.replace(wind_mps=(0.0, 3.0, 0.0))),
        ("no keeper", DEFAULT.replace(keeper=None)),
        ("no wall", DEFAULT.replace(wall=None)),
    ):
        s = ACADEMY.for_scenario(s)
        kick = solve(s, "default", seed=0).kick
        ref = evaluate(s, kick, ACADEMY.scatter, REFERENCE_COPIES, seed=99, estimator="plain")
        out.append((name, s, kick, ref))
    return out


def test_the_estimate_agrees_with_plain_monte_carlo_within_its_interval(situations):
    for name, s, kick, ref in situations:
        r = evaluate(s, kick, ACADEMY.scatter, 300, seed=5, estimator="control-variate")
        assert r.estimator == "control-variate"
        ref_sd = math.sqrt(ref.p_goal * (1 - ref.p_goal) / REFERENCE_COPIES)
        half = (r.ci95[1] - r.ci95[0]) / 2
        # Both are estimates: the gap is within the new interval and the reference's.
        assert abs(r.p_goal - ref.p_goal) <= half + 2 * ref_sd, name
        assert sum(r.shares.values()) == pytest.approx(1.0, abs=0.02), name
        assert set(r.shares) == set(CATEGORIES)
        assert r.shares["goal"] == r.p_goal


def test_its_interval_covers_and_is_narrower_than_plain_at_the_same_flights(situations):
    # Against a hard-edged keeper (the elite profile: saved when his margin is
    # positive), the edge the surrogate models. The fitted league keeper's save is a
    # probability of his margin, which the plain estimate already averages and the
    # surrogate does not model, so there the opt-in estimator gains less.
    import dataclasses

    from physics.keeper import load_profile

    _, s, kick, _ = situations[0]
    s = s.replace(keeper=dataclasses.replace(s.keeper, profile=load_profile("elite")))
    ref = evaluate(s, kick, ACADEMY.scatter, REFERENCE_COPIES, seed=99, estimator="plain")
    covered, cv_half, plain_half = 0, [], []
    seeds = range(12)
    for seed in seeds:
        r = evaluate(s, kick, ACADEMY.scatter, 300, seed=1000 + seed, estimator="control-variate")
        lo, hi = r.ci95
        covered += lo <= ref.p_goal <= hi
        cv_half.append((hi - lo) / 2)
        p = evaluate(s, kick, ACADEMY.scatter, 300, seed=1000 + seed, estimator="plain")
        plain_half.append((p.ci95[1] - p.ci95[0]) / 2)
    assert covered >= 10  # 95 % intervals: 12 of 12 expected, 10 allows for chance
    assert np.median(cv_half) < 0.8 * np.median(plain_half)


def test_few_flights_fall_back_to_plain_monte_carlo_and_bad_input_is_named():
    kick = solve(DEFAULT, "default", seed=0).kick
    r = evaluate(DEFAULT, kick, ACADEMY.scatter, n=cv.MIN_FLIGHTS - 1, seed=2,
                 estimator="control-variate")
    assert r.estimator == "plain" and 0.0 <= r.ci95[0] <= r.p_goal <= r.ci95[1] <= 1.0
    one = evaluate(DEFAULT, kick, ACADEMY.scatter, n=1, seed=2, estimator="control-variate")
    assert one.n == 1 and one.p_goal in (0.0, 1.0)
    with pytest.raises(ValueError, match="number of copies must be at least 1, got 0"):
        evaluate(DEFAULT, kick, ACADEMY.scatter, n=0)
    with pytest.raises(ValueError, match="estimator must be one of plain, control-variate"):
        evaluate(DEFAULT, kick, ACADEMY.scatter, n=300, estimator="sobol")


def test_traced_flights_are_the_batch_flights():
    """fly_traced flies the same kicks as physics.flight.fly_on (grass included)."""
    from physics.chance import (
        genes_from_terms,
        line_params,
        perturbed_terms,
        standard_normals,
        terms_array,
    )
    from physics.flight import fly_on

    s = ACADEMY.for_scenario(DEFAULT)
    kick = solve(s, "default", seed=0).kick
    genes = genes_from_terms(perturbed_terms(terms_array(kick, s), ACADEMY.scatter,
                                             standard_normals(200, 4)), s)
    p = line_params(s)
    a = fly_on(s, p, genes)
    b, faces = cv.fly_traced(s, p, genes)
    assert np.array_equal(a.outcomes, b.outcomes)
    assert np.allclose(a.ends_m, b.ends_m, atol=1e-9)
    # Every copy passes (or, stopped by the wall, is carried to) both faces, front first.
    assert np.all(np.isfinite(faces))
    assert np.all(faces[:, 5] >= faces[:, 2])
    walled = b.outcomes == L.WALL
    assert walled.any() and (~walled).any()


@settings(max_examples=60, deadline=None)
@given(w=st.floats(-3, 3), h=st.floats(-3, 3), half_w=st.floats(0.05, 2),
       half_h=st.floats(0.05, 2))
def test_the_wall_seen_edge_on_is_the_kernels_box(w, h, half_w, half_h):
    box = kernels.box_signed_distance(0.0, w, h, 1e6, half_w, half_h)
    got = cv.rect_distance(np.array([w]), np.array([h]), half_w, half_h)[0]
    assert got == pytest.approx(box, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(t=st.floats(-0.5, 2.0))
def test_the_wall_top_is_the_kernels(t):
    p = DEFAULT.params()
    assert cv.wall_top(p, np.array([t]))[0] == pytest.approx(kernels.wall_top(p, t))


def test_the_forgiving_kick_beats_the_needle_and_a_reference_from_the_old_search():
    """The four-man scenario, academy, seed 0: the search finds a kick scoring 18.6 % on
    20,000 plain copies against the fitted league keeper (the needle kick 7.9 %; measured
    2026-12-22 on the issue-28 fit); it must score clearly more than the needle kick and at
    least 16 % here (6,000 copies: a standard error of 0.5 points)."""
    s = ACADEMY.for_scenario(DEFAULT)
    r = solve(s, "default", seed=0, objective="forgiving", player=ACADEMY)
    forgiving = evaluate(s, r.kick, ACADEMY.scatter, 6000, seed=7, estimator="plain").p_goal
    needle = evaluate(s, r.needle, ACADEMY.scatter, 6000, seed=7, estimator="plain").p_goal
    assert forgiving > needle + 0.07
    assert forgiving >= 0.16
