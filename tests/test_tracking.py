"""The keeper who tracks the ball (physics/core/tracking.py via physics/keeper.py):
the path he sees, and the saves he makes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics import keeper as K
from physics.core import tracking as T
from physics.flight import simulate
from physics.kick import Kick
from physics.scenario import load
from physics.solvers import solve


@pytest.fixture(scope="module")
def curler():
    s = load("four-man").replace(keeper=None)
    r = solve(s, seed=0)
    return s, r.kick, simulate(s, r.kick)


def test_the_rebuilt_path_follows_the_flown_curler_to_a_few_centimetres(curler):
    s, kick, flight = curler
    rows = K.paths(np.asarray(kick.genes())[None, :], flight.end_m[None, :],
                   np.array([flight.t_s]), flight.velocities_mps[-1:])
    k = np.zeros(T.K_COLS)
    k[T.K_BX:T.K_BZ + 1] = s.ball_position_m
    out = np.empty(6)
    worst = 0.0
    for t, r in zip(flight.times_s, flight.positions_m, strict=True):
        T.ball_state(k, rows[0], t, out)
        worst = max(worst, float(np.linalg.norm(out[:3] - r)))
    # The curler bends 1-2 m; its Hermite rebuild stays within 5 cm of the flight.
    assert worst < 0.05


def keeper_against(s, kick, **changes):
    pr = dataclasses.replace(K.load_profile("elite"), **changes)
    s2 = s.replace(keeper=K.Keeper(pr, depth_m=0.8))
    flight = simulate(s2.replace(keeper=None), kick)
    return K.judge_flight(s2, flight)[1]


def test_a_shot_at_the_keeper_is_saved_and_the_top_corner_beats_him(curler):
    s, kick, _ = curler
    corner = keeper_against(s, kick)
    assert not corner.saved[0] and corner.margin_m[0] < 0
    # The same kind of kick at his body (the middle, chest high).
    at_him = solve(s.replace(target_m=(0.0, 0.6, 1.2), wall=None), seed=0).kick
    j = keeper_against(s.replace(target_m=(0.0, 0.6, 1.2), wall=None), at_him)
    assert j.saved[0]


@pytest.mark.parametrize("n2,n3,spin", [(-0.06, 0.17, 100.0), (-0.03, 0.17, 80.0),
                                          (-0.06, 0.2, 60.0)])
def test_reading_the_curve_gets_him_nearer_a_curler_than_its_heading(n2, n3, spin):
    # Dessing & Craig (2010): steering by the current heading is fooled by the
    # bend. Launched at the middle, curling right into the keeper's far corner.
    s = load("four-man").replace(keeper=None, wall=None)
    kick = Kick.from_genes([26.0, -1.0, n2, n3, spin, 0.0, 0.0, -1.0])
    flight = simulate(s, kick)
    assert flight.outcome == "goal" and flight.end_m[1] > 2.0
    margins = []
    for m in (0.0, 1.0):
        # No limit on how far he goes, so that the two differ only in where they
        # steer (with the elite's 2 m both end at the limit, a corner away).
        pr = dataclasses.replace(K.load_profile("elite"), reads_curve=m, max_dive_m=6.0)
        s2 = s.replace(keeper=K.Keeper(pr, depth_m=0.8, offset_m=0.0))
        margins.append(K.judge_flight(s2, flight)[1].margin_m[0])
    assert margins[1] > margins[0] + 0.04


def test_a_slow_ball_that_kicks_back_off_the_grass_is_still_his():
    # A lob from 24 m lands 3.5 m to his left, skids off the grass to his right and
    # rolls in by the middle 3.4 s after the strike: he ran left first, but his
    # steps and dive limit how far he gets from his set-up, not how far he has run.
    s = load("four-man").replace(wall=None, ball_position_m=(24.0, 0.0, 0.11))
    v0 = np.array([-11.0, 2.2, 8.8])
    genes = np.array([[np.linalg.norm(v0), *(v0 / np.linalg.norm(v0)), 0.0, 0.0, 0.0, 1.0]])
    bounce = {"mask": np.array([True]), "t_s": np.array([1.77]),
              "r_m": np.array([[6.95, 3.5, 0.11]]), "v_in": np.array([[-8.0, 0.2, -7.7]]),
              "v_out": np.array([[-4.45, -2.3, 4.6]])}
    end = np.array([[0.0, -0.1, 0.23]])
    rows = K.paths(genes, end, np.array([3.39]), np.array([[-2.5, -1.2, -1.0]]), bounce)
    pr = dataclasses.replace(K.load_profile("elite"), gain_per_s=2.0, lag_s=0.1,
                             max_dive_m=2.0, reads_curve=0.0)
    keeper = K.Keeper(pr, depth_m=0.8, offset_m=0.0)
    s = s.replace(keeper=keeper)
    result = np.empty(4)
    path = np.empty((400, 3))
    n = T.track_lane(K.keeper_vector(K.setup(s, keeper), s), rows[0], result, path)
    assert path[:n, 1].max() > 1.5  # he went left with the heading first
    assert result[0] > 0.0  # and came back in time
    assert abs(path[n - 1, 1] - end[0, 1]) < 0.6


@settings(max_examples=25, deadline=None)
@given(onset=st.floats(0.0, 0.6), later=st.floats(0.01, 0.4), aim=st.floats(-3.0, 3.0))
def test_against_a_kick_without_spin_a_later_onset_never_helps(onset, later, aim):
    # Without spin the heading he steers by is right from the strike, so waiting
    # only costs him time. (Against a curler it can help: an early start follows
    # the heading the bend will betray, Dessing & Craig 2010.)
    s = load("four-man").replace(keeper=None, wall=None)
    kick = Kick.from_genes([27.0, -1.0, aim / 22.0, 0.09, 0.0, 0.0, 0.0, 1.0])
    a = keeper_against(s, kick, reaction_s=onset).margin_m[0]
    b = keeper_against(s, kick, reaction_s=min(onset + later, 1.0)).margin_m[0]
    # Not to the micron: his steering acts on where he was `lag_s` ago, and a delayed
    # pursuit overshoots a little, by a different amount for each start. Over 3,000
    # random cases the most a later start gained him was 1.9 mm (onset 0.20 s, 60 ms
    # later, aim 2.1 m); hypothesis once found 0.3 mm against the old 1e-6 bound.
    assert b <= a + 5e-3


def test_he_never_gets_further_from_his_set_up_than_his_dive_allows(curler):
    s, kick, _ = curler
    j = keeper_against(s, kick, max_dive_m=1.2, gain_per_s=30.0)
    off = np.linalg.norm(j.path[:, 1:3] - j.path[0, 1:3], axis=1)
    assert off.max() <= 1.2 + 1e-6 and off.max() > 1.1  # he goes to the limit, no further
    steps = np.linalg.norm(np.diff(j.path[:, 1:3], axis=0), axis=1)
    dt = np.diff(j.path[:, 0])
    assert np.all(steps <= 3.9 * dt + 1e-9)  # never faster than his dive speed
