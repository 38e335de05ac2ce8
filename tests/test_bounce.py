"""The ball after the grass (physics/core/bounce.py): the bounce's laws, the roll, and
the shots it changes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics.chance import line_params
from physics.core import bounce as Bn
from physics.core import layout as L
from physics.flight import fly_on, fly_population, simulate
from physics.kick import Kick
from physics.scenario import load


@pytest.fixture(scope="module")
def scenario():
    return load("default").replace(wall=None, keeper=None)


def roll(p, r, v, w=(0.0, 0.0, 0.0), t=0.5, early=False):
    after = np.empty(Bn.A_COLS)
    trace = np.zeros((4000, 7))
    rows = Bn.roll_on(p, np.array(r, float), np.array(v, float), np.array(w, float), t, after,
                      trace, early)
    return after, trace[:rows]


def test_a_dropped_ball_comes_back_to_e_squared_of_its_height(scenario):
    # Dropped from 2 m onto grass (the FIFA rebound test): it rises to e^2 * 2 m,
    # less a little drag.
    p = scenario.params()
    r = scenario.ball_radius_m
    v = math.sqrt(2 * 9.81 * 2.0)
    _, trace = roll(p, (20.0, 0.0, r), (0.0, 0.0, -v))
    first_peak = trace[: np.argmax(trace[:, 6] < 0) + 1, 3].max() - r
    assert first_peak == pytest.approx(Bn.RESTITUTION**2 * 2.0, rel=0.04)
    assert first_peak < Bn.RESTITUTION**2 * 2.0  # drag only takes height away


def test_topspin_keeps_more_pace_off_the_bounce_than_backspin(scenario):
    # Towards the goal (-x), topspin turns the ball's top towards -x: omega_y < 0.
    # Near rolling (omega R close to v) the contact point barely slides; with
    # backspin it slides the whole impact and loses mu (1 + e) |v_z|.
    p = scenario.params()
    r = scenario.ball_radius_m
    v = (-20.0, 0.0, -4.0)
    top, _ = roll(p, (15.0, 0.0, r), v, (0.0, -150.0, 0.0))
    back, _ = roll(p, (15.0, 0.0, r), v, (0.0, 150.0, 0.0))
    assert back[Bn.A_UX] == pytest.approx(-20.0 + Bn.FRICTION * (1 + Bn.RESTITUTION) * 4.0)
    assert np.hypot(*top[Bn.A_UX:Bn.A_UX + 2]) > np.hypot(*back[Bn.A_UX:Bn.A_UX + 2])
    # The friction impulse never reverses the ball's run.
    assert back[Bn.A_UX] < 0.0


def test_a_bounce_never_adds_energy(scenario):
    p = scenario.params()
    r = scenario.ball_radius_m
    for w in ((0.0, -80.0, 0.0), (0.0, 80.0, 0.0), (0.0, 0.0, 50.0), (30.0, 0.0, 0.0)):
        after, _ = roll(p, (15.0, 0.0, r), (-18.0, 2.0, -5.0), w)
        v_out = after[Bn.A_UX:Bn.A_UX + 3]
        assert np.dot(v_out, v_out) < 18.0**2 + 2.0**2 + 5.0**2


def test_a_rolling_ball_stops_where_its_rolling_resistance_says(scenario):
    p = scenario.params()
    r = scenario.ball_radius_m
    after, _ = roll(p, (40.0, 0.0, r), (-5.0, 0.0, -0.01))
    travelled = 40.0 - after[Bn.A_RX]
    # v^2 / 2a on grass; drag takes a little more, never less.
    assert int(after[Bn.A_OUT]) == L.GROUND
    assert 0.8 * 25 / (2 * Bn.ROLL_DECEL_MPS2) < travelled <= 25 / (2 * Bn.ROLL_DECEL_MPS2)


def test_a_low_shot_that_lands_short_can_still_score(scenario):
    # Driven low at the middle of an empty goal: it meets the grass first.
    kick = Kick.from_genes([24.0, -1.0, 0.0, 0.02, 0.0, 0.0, 0.0, 1.0])
    paper_like = simulate(scenario.replace(aero="paper"), kick)
    assert paper_like.outcome == "ground"
    flight = simulate(scenario, kick)
    assert flight.outcome == "goal"
    assert flight.bounce is not None
    assert np.all(flight.positions_m[:, 2] >= scenario.ball_radius_m - 1e-9)
    assert flight.positions_m[-1, 0] == pytest.approx(0.0, abs=1e-6)
    assert np.all(np.diff(flight.times_s) > 0)


def test_the_paper_scenario_still_ends_at_the_first_contact():
    s = load("paper")
    assert not Bn.applies(s)
    genes = np.array([[20.0, -1.0, 0.0, -0.05, 0.0, 0.0, 0.0, 1.0]])
    a = fly_population(line_params(s), genes)
    b = fly_on(s, line_params(s), genes)
    assert b.bounce is None and np.array_equal(a.outcomes, b.outcomes)


@settings(max_examples=60, deadline=None)
@given(vx=st.floats(-35, -0.5), vy=st.floats(-10, 10), vz=st.floats(-20, -0.01),
       wx=st.floats(-120, 120), wy=st.floats(-120, 120), wz=st.floats(-120, 120),
       x=st.floats(0.5, 40), y=st.floats(-30, 30))
def test_any_ball_on_the_grass_ends_finite_above_the_grass_and_in_time(
        scenario, vx, vy, vz, wx, wy, wz, x, y):
    p = line_params(scenario)
    after, trace = roll(p, (x, y, scenario.ball_radius_m), (vx, vy, vz), (wx, wy, wz))
    assert np.all(np.isfinite(after))
    assert int(after[Bn.A_OUT]) in (L.GOAL, L.NET, L.LINE, L.GROUND, L.WALL)
    assert after[Bn.A_RX + 2] >= scenario.ball_radius_m - 1e-9
    assert after[Bn.A_T] <= 0.5 + Bn.T_AFTER_MAX_S + Bn.DT_ROLL_S  # to within a step
    if len(trace):
        assert trace[:, 3].min() >= scenario.ball_radius_m - 1e-9
    # The Monte Carlo's short cut (a rolling ball that cannot reach the line) never
    # changes an outcome.
    quick, _ = roll(p, (x, y, scenario.ball_radius_m), (vx, vy, vz), (wx, wy, wz), early=True)
    assert int(quick[Bn.A_OUT]) == int(after[Bn.A_OUT])
