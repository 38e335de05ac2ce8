"""One home for each number (issue 20): the limits table, the Laws of the Game's
numbers, the goal-line crossing, and the finite-number test."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from physics import limits, pitch
from physics.coaching.session import check_terms
from physics.flight import simulate
from physics.kick import KickError, LaunchTerms, from_launch_terms
from physics.limits import ENTERED, KICK, WHAT_IF, Range
from physics.scenario import load
from physics.schema import finite


def test_a_screen_takes_only_kicks_the_model_takes():
    """What a screen lets a coach type, and the What-if sliders' travel, lie inside
    what the model takes from a file: no value one place takes is refused by another."""
    assert ENTERED.within(KICK) and WHAT_IF.within(KICK)
    assert not KICK.within(ENTERED)  # the table can tell (the check can fail)


def test_check_terms_reads_the_table():
    top_mps = KICK.speed_kmh.hi / 3.6
    ok = LaunchTerms(speed_mps=top_mps - 0.1, launch_deg=15.0, azimuth_deg=0.0,
                     spin_rpm=KICK.spin_rpm.hi, axis_tilt_deg=90.0)
    check_terms(ok)
    with pytest.raises(KickError, match="beyond any human kick"):
        check_terms(dataclasses.replace(ok, speed_mps=top_mps + 0.1))
    with pytest.raises(KickError, match="beyond any kick"):
        check_terms(dataclasses.replace(ok, spin_rpm=KICK.spin_rpm.hi + 1))
    with pytest.raises(KickError, match=r"launch_deg must lie in \(-90, 90\)"):
        check_terms(dataclasses.replace(ok, launch_deg=90.0))


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_range_checks_what_it_contains(value):
    r = Range(10.0, 200.0, "km/h")
    if r.contains(value):
        assert r.check(value, "ball speed") == value
    else:
        with pytest.raises(ValueError, match="ball speed must lie in 10-200 km/h"):
            r.check(value, "ball speed")


def test_an_open_end_is_out():
    r = Range(0.0, 216.0, "km/h", lo_open=True)
    assert not r.contains(0.0) and r.contains(1e-9) and r.contains(216.0)
    with pytest.raises(ValueError):
        Range(5.0, 5.0)


def test_a_scenario_file_and_an_observed_flight_are_checked_against_the_table():
    """The scenario file's ranges and a session's observed columns are rows of the
    table too: a value just past a row's end is refused, naming the field."""
    from physics.coaching.session import OBSERVED_COLUMNS, parse_observed
    from physics.scenario import ScenarioError, from_dict

    assert all(isinstance(r, Range) for r in limits.SCENARIO_RANGES.values())
    assert set(limits.OBSERVED) == set(OBSERVED_COLUMNS)
    gravity = limits.SCENARIO_RANGES["gravity"]
    raw = load("default").to_json()
    raw["gravity"] = gravity.hi * 1.01
    with pytest.raises(ScenarioError, match="gravity"):
        from_dict(raw)
    raw["gravity"] = gravity.hi
    assert from_dict(raw).gravity_mps2 == gravity.hi
    height = limits.OBSERVED["cross_z_m"]
    assert parse_observed({"cross_y_m": "1.0", "cross_z_m": f"{height.hi}"}) is not None
    with pytest.raises(KickError, match="cross_z_m"):
        parse_observed({"cross_y_m": "1.0", "cross_z_m": f"{height.hi + 0.1}"})


def test_the_laws_of_the_game():
    """Law 1: the goal 7.32 x 2.44 m, the penalty area 16.5 m deep and 40.32 m wide,
    the goal area 5.5 m deep and 18.32 m wide; Law 13: 9.15 m."""
    assert pitch.GOAL_WIDTH_M == 7.32 and pitch.GOAL_HEIGHT_M == 2.44
    assert math.isclose(2 * pitch.PENALTY_AREA_HALF_WIDTH_M, 40.32)
    assert math.isclose(2 * pitch.GOAL_AREA_HALF_WIDTH_M, 18.32)
    assert pitch.WALL_DISTANCE_M == 9.15 == pitch.CIRCLE_RADIUS_M
    assert load("default").goal_width_m == pitch.GOAL_WIDTH_M


def kick_at_goal():
    s = load("default")
    terms = LaunchTerms(speed_mps=28.0, launch_deg=14.0, azimuth_deg=0.0, spin_rpm=0.0,
                        axis_tilt_deg=90.0)
    return s, simulate(s.replace(wall=None, keeper=None),
                       from_launch_terms(terms, s.ball_position_m, s.target_m))


def test_the_crossing_interpolates_between_the_samples_either_side():
    s, flight = kick_at_goal()
    c = flight.crossing()
    x = flight.positions_m[:, 0]
    i = int(np.nonzero(x <= 0)[0][0])
    w = x[i - 1] / (x[i - 1] - x[i])
    assert math.isclose(c.y_m, (1 - w) * flight.positions_m[i - 1, 1] + w
                        * flight.positions_m[i, 1], abs_tol=1e-12)
    assert flight.times_s[i - 1] <= c.t_s <= flight.times_s[i]
    speeds = np.linalg.norm(flight.velocities_mps[i - 1:i + 1], axis=1)
    assert speeds.min() - 1e-9 <= c.speed_mps <= speeds.max() + 1e-9
    assert 0 < c.z_m < s.goal_height_m  # the speed label sits where the card says


def test_the_crossing_of_a_flight_that_stops_short_or_on_the_line():
    _, flight = kick_at_goal()
    x = flight.positions_m[:, 0]
    before = int(np.nonzero(x <= 0)[0][0])  # samples in front of the line only
    short = dataclasses.replace(flight, positions_m=flight.positions_m[:before],
                                velocities_mps=flight.velocities_mps[:before],
                                times_s=flight.times_s[:before],
                                end_m=flight.positions_m[before - 1])
    assert short.crossing() is None
    on_line = dataclasses.replace(short, end_m=np.array([0.0, 1.0, 1.5]))
    c = on_line.crossing()
    assert (c.y_m, c.z_m) == (1.0, 1.5)


@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                 st.booleans(), st.text(max_size=3), st.none()))
def test_finite_is_one_test(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        expected = False
    elif isinstance(value, int):
        try:
            expected = math.isfinite(float(value))
        except OverflowError:  # beyond what a float holds
            expected = False
    else:
        expected = math.isfinite(value)
    assert finite(value) == expected
    assert not finite(10**400) and not finite(np.bool_(True)) and finite(np.float64(2.0))


@pytest.fixture(scope="module")
def app(built_app):
    return built_app


def test_the_gui_reads_its_bounds_from_the_table(app):
    c = app.controls.c
    assert (c.speed.min, c.speed.max) == (WHAT_IF.speed_kmh.lo, WHAT_IF.speed_kmh.hi)
    assert (c.spin.min, c.spin.max) == (WHAT_IF.spin_rpm.lo, WHAT_IF.spin_rpm.hi)
    assert (c.wall_distance.min, c.wall_distance.max) == (limits.WALL_DISTANCE.lo,
                                                          limits.WALL_DISTANCE.hi)
    k = app.coaching.c
    assert (k.speed.min, k.speed.max) == (ENTERED.speed_kmh.lo, ENTERED.speed_kmh.hi)
    assert (k.spin.min, k.spin.max) == (ENTERED.spin_rpm.lo, ENTERED.spin_rpm.hi)
