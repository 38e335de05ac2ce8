"""Issue 32: the forgiving search's pool of flown copies (physics/solvers/pool.py,
physics/core/pool.py) and the race of its finalists (physics/solvers/race.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics.chance import evaluate, genes_from_terms, terms_array
from physics.core import pool as kernel
from physics.kick import Kick
from physics.player import Scatter, load_player
from physics.scenario import load
from physics.solvers import pool
from physics.solvers.race import race


@pytest.fixture(scope="module")
def setting():
    player = load_player("academy")
    return player, player.for_scenario(load("default"))


def kick_of(terms5, s) -> Kick:
    full = np.zeros((1, 6))
    full[0, :5] = terms5
    return Kick.from_genes(genes_from_terms(full, s)[0])


def test_effective_copies_at_a_batch_centre_are_the_gaussian_formula():
    """One batch from N(0, (k sd)^2), reweighted to N(0, sd^2): the expected ESS
    fraction is prod over the 5 terms of sqrt(2k^2 - 1) / k^2 (a Gaussian
    integral), 0.78 for k = 1.2."""
    rng = np.random.default_rng(3)
    k, n = 1.2, 40_000
    sd = np.array([2.0, 5.0, 2.0, 80.0, 13.0])
    z = rng.standard_normal((n, 5)) * sd * k
    log_q = kernel.mixture_log_density(z, np.zeros((1, 5)), (sd * k)[None], np.array([n * 1.0]))
    chance, ess = kernel.reweighted_scores(z, log_q, np.ones(n), np.zeros((1, 5)), sd[None])
    expected = (math.sqrt(2 * k * k - 1) / (k * k)) ** 5
    assert chance[0] == pytest.approx(1.0)
    assert ess[0] / n == pytest.approx(expected, rel=0.03)


def test_the_reweighted_mean_of_a_known_function_is_its_gaussian_mean():
    """score = 1 where the speed term exceeds a threshold: the reweighted estimate
    for a candidate shifted half a spread from the batch's centre is Phi's tail."""
    rng = np.random.default_rng(5)
    n = 60_000
    sd = np.array([2.0, 4.0, 1.5, 60.0, 12.0])
    z = rng.standard_normal((n, 5)) * sd * 1.2
    log_q = kernel.mixture_log_density(z, np.zeros((1, 5)), (sd * 1.2)[None], np.array([n * 1.0]))
    score = (z[:, 0] > 1.0).astype(float)
    x = np.array([[1.0, 2.0, -0.75, 30.0, 6.0]])  # half a spread off in every term
    chance, _ = kernel.reweighted_scores(z, log_q, score, x, sd[None])
    truth = 0.5  # P(speed > 1) for speed ~ N(1, 2^2)
    assert chance[0] == pytest.approx(truth, abs=0.01)


@settings(max_examples=25, deadline=None)
@given(st.floats(-179.0, 179.0), st.floats(-30.0, 30.0))
def test_the_tilt_weighs_the_nearer_way_round(tilt_deg, offset_deg):
    """A copy's tilt 360 degrees away is the same spin axis: it weighs the same."""
    z = np.array([[0.0, 0.0, 0.0, 0.0, tilt_deg + offset_deg],
                  [0.0, 0.0, 0.0, 0.0, tilt_deg + offset_deg + 360.0]])
    sd = np.ones((1, 5)) * [1, 1, 1, 1, 13.0]
    log_q = np.zeros(2)
    chance, ess = kernel.reweighted_scores(z, log_q, np.array([1.0, 0.0]),
                                           np.array([[0.0, 0.0, 0.0, 0.0, tilt_deg]]), sd)
    assert chance[0] == pytest.approx(0.5)
    assert ess[0] == pytest.approx(2.0)


def test_the_pool_agrees_with_plain_copies_of_a_nearby_kick(setting):
    """Copies flown around one kick, reweighted to a kick a third of a spread away,
    give its chance as its own plain copies do (within both's noise)."""
    player, s = setting
    obj = pool.PooledObjective(s, player, seed=1, batch=3000, max_flights=3000)
    centre = np.array([27.0, 24.0, -3.0, 600.0, 165.0])
    obj.add_batch(centre)
    sd = pool.spreads(centre[None], player.scatter)[0]
    near = centre + sd / 3 * np.array([1, -1, 1, -1, 1])
    chance, ess = obj.estimate(near[None])
    plain = evaluate(s, kick_of(near, s), player.scatter, 8000, seed=9)
    # The pool's score is the smoothed one (a 5 cm sigmoid at the frame): it differs
    # from the share that went in by a fraction of a point.
    se = math.sqrt(chance[0] * (1 - chance[0]) / ess[0] + plain.p_goal * (1 - plain.p_goal) / 8000)
    assert ess[0] > 1500
    assert abs(chance[0] - plain.p_goal) < 3 * se + 0.005


def test_a_leader_far_from_the_pool_gets_copies_of_its_own(setting):
    """The objective flies a batch around a candidate the pool cannot vouch for,
    and never more than its budget allows."""
    player, s = setting
    obj = pool.PooledObjective(s, player, seed=2, batch=400, max_flights=800)
    near = np.array([[27.0, 24.0, -3.0, 600.0, 165.0]])
    far = near + pool.spreads(near, player.scatter) * [-2.0, -2.0, 2.0, -2.0, 2.0]
    farther = near - pool.spreads(near, player.scatter) * 3
    genes = lambda t: genes_from_terms(np.hstack([t, np.zeros((len(t), 1))]), s)  # noqa: E731
    obj(genes(near))
    assert obj.flights == 400
    assert obj.estimate(far)[1][0] < 5.0  # the pool can hardly vouch for it
    obj(genes(far))  # alone, it leads its generation
    assert obj.flights == 800
    assert obj.estimate(far)[1][0] > pool.MIN_ESS
    obj(genes(farther))
    assert obj.flights == 800  # held at its budget


def test_a_player_without_scatter_in_a_term_gets_a_finite_cost(setting):
    player, s = setting
    exact = player.__class__(**{**player.__dict__, "scatter": Scatter(2.0, 3.0, 0.0, 50.0, 0.0)})
    obj = pool.PooledObjective(s, exact, seed=0, batch=100, max_flights=100)
    batch = obj(genes_from_terms(np.array([[27.0, 24.0, -3.0, 600.0, 165.0, 0.0]]), s))
    assert np.all(np.isfinite(batch.costs))


def test_the_race_picks_the_kick_that_scores_more(setting):
    """Of a forgiving kick and the same kick aimed 6 degrees wide, the race keeps
    the first, whatever order they come in."""
    player, s = setting
    good = np.array([27.5, 24.0, -3.0, 700.0, 165.0])
    wide = good + np.array([0, 0, 6.0, 0, 0])
    for kicks in ([good, wide], [wide, good, wide]):
        standing = race(s, player, [kick_of(k, s) for k in kicks], seed=4)
        assert np.allclose(terms_array(kick_of(kicks[standing.winner], s), s)[:5], good,
                           atol=1e-6)
        assert standing.flights > 0


def test_the_forgiving_search_scores_at_least_its_start_and_reports_its_work(setting):
    from physics.solvers import solve

    player, s = setting
    r = solve(s, "default", seed=3, objective="forgiving", player=player)
    assert r.robustness.p_goal >= r.needle_robustness.p_goal
    reasons = r.stop_reasons
    assert reasons["restarts"] == 3
    assert 0 < reasons["pool_flights"] <= 3 * 4000
    assert reasons["race_flights"] > 0


def test_a_time_budget_is_the_forgiving_stage_s_not_each_run_s(setting):
    """20 ms for the stage: the first run spends it, and no further run starts."""
    from physics.solvers import solve

    player, s = setting
    r = solve(s, "default", seed=3, objective="forgiving", player=player, time_budget_s=0.02)
    assert r.stop_reasons["restarts"] == 1
    assert "time_budget_s" in r.stop_reasons
