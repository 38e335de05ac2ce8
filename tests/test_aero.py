"""The aerodynamic models: the published coefficients at tabulated points, the
measured drag's continuity through the crisis, the kernel against the plain
formulas, and the paper's model unchanged bit for bit."""

import math
from pathlib import Path

import numpy as np
import pytest

from physics import aero
from physics.core import kernels
from physics.flight import fly_population, simulate
from physics.kick import LaunchTerms, from_launch_terms
from physics.scenario import load

PAPER = load("paper")
DEFAULT = load("default")
GOLDEN = Path(__file__).parent / "data" / "paper_flights_v1.npz"


def at_fit_conditions(speed_mps):
    """The Reynolds number of a speed in the conditions of Goff & Carre's fit."""
    return aero.RE_PER_MPS_AT_FIT * speed_mps


@pytest.mark.parametrize("speed, published", [
    # Goff & Carre (2010) eq. (3), evaluated by hand: 0.155 + 0.346 / (1 + e^((v-12.19)/1.309)).
    (0.0, 0.155 + 0.346 / (1 + math.exp(-12.19 / 1.309))),
    (12.19, 0.155 + 0.346 / 2),  # the crisis' midpoint: 0.328
    (15.0, 0.155 + 0.346 / (1 + math.exp(2.81 / 1.309))),
    (30.0, 0.155 + 0.346 / (1 + math.exp(17.81 / 1.309))),
])
def test_measured_drag_without_spin_is_goff_and_carres_eq_3(speed, published):
    assert aero.measured_drag_coefficient(at_fit_conditions(speed), 0.0) == pytest.approx(
        published, rel=1e-12)
    assert aero.goff_carre_no_spin(speed) == pytest.approx(published, rel=1e-12)
    assert aero.measured_drag_coefficient(at_fit_conditions(12.19), 0.0) == pytest.approx(0.328)


@pytest.mark.parametrize("spin_parameter, published", [
    # Eq. (4) as published, 0.4127 S^0.3056.
    (s, 0.4127 * s**0.3056) for s in (0.06, 0.1, 0.2, 0.3, 0.5, 0.8)
])
def test_measured_drag_of_a_spinning_ball_above_the_crisis_is_eq_4(spin_parameter, published):
    # At 35 m/s the laminar share is e^-17.4: eq. (4) to a part in 10^7.
    cd = aero.measured_drag_coefficient(at_fit_conditions(35.0), spin_parameter)
    assert cd == pytest.approx(published, rel=1e-6)
    assert aero.goff_carre_spinning(spin_parameter) == pytest.approx(published, rel=1e-12)


def test_measured_drag_sits_where_measured_balls_do_in_the_free_kick_range():
    # The yardstick: 0.25-0.3 for a spinning ball at 21-30 m/s, where the
    # paper's Chow curve gives about 0.08-0.095.
    p = DEFAULT.params()
    re_per_mps = 2 * DEFAULT.ball_radius_m * DEFAULT.air_density_kg_m3 / DEFAULT.air_viscosity_pa_s
    for speed in (21.0, 25.0, 30.0):
        s = DEFAULT.ball_radius_m * 2 * math.pi * 10 / speed  # 10 rev/s
        assert 0.24 <= aero.measured_drag_coefficient(re_per_mps * speed, s) <= 0.31
        assert 0.07 <= aero.chow_drag_coefficient(re_per_mps * speed) <= 0.1
    assert p[kernels.AERO] == 1


@pytest.mark.parametrize("spin_parameter, published", [
    # Palmer (2005) eq. 7.56, 0.385 S^0.25.
    (0.1, 0.385 * 0.1**0.25), (0.3, 0.385 * 0.3**0.25), (0.5, 0.385 * 0.5**0.25), (1.0, 0.385),
])
def test_measured_lift_is_the_sheffield_fit(spin_parameter, published):
    assert aero.measured_lift_coefficient(spin_parameter) == pytest.approx(published, rel=1e-12)
    assert 0.28 < aero.measured_lift_coefficient(0.3) < 0.29  # near the data's plateau


def test_measured_lift_levels_off_where_the_papers_keeps_growing():
    s = np.linspace(0.3, 1.0, 50)
    measured = aero.vectorised(aero.measured_lift_coefficient)(s)
    paper = aero.vectorised(aero.paper_lift_coefficient)(s)
    # From S = 0.3 to 1 the measured C_L grows by a third, the paper's elevenfold.
    assert measured[-1] / measured[0] < 1.4
    assert paper[-1] / paper[0] > 10
    assert np.all(np.diff(measured) > 0)


def test_measured_drag_is_continuous_through_the_crisis_and_in_spin():
    re = np.linspace(0.3, 3.0, 200_001) * aero.RE_CRISIS
    for s in (0.0, 0.03, 0.05, 0.1, 0.3, 0.6):
        cd = aero.vectorised(aero.measured_drag_coefficient)(re, s)
        jumps = np.abs(np.diff(cd))
        # A jump would stay as the grid is refined; a continuous curve's steps shrink
        # with it. The steepest slope of the logistic is b / (4 w) in Re.
        slope = aero.GC_DROP / (4 * aero.RE_CRISIS_WIDTH)
        assert jumps.max() <= 1.01 * slope * (re[1] - re[0])
    # Chow's curve, by contrast, jumps sixfold at Re = 3e5.
    assert aero.chow_drag_coefficient(3e5) / aero.chow_drag_coefficient(3e5 * (1 + 1e-9)) > 5
    # In S, across the point where eq. (4) meets the no-spin floor (S ~ 0.04).
    s = np.linspace(0.0, 0.1, 100_001)
    cd = aero.vectorised(lambda x: aero.measured_drag_coefficient(at_fit_conditions(30), x))(s)
    assert np.abs(np.diff(cd)).max() < 1e-5


def test_the_kernel_computes_the_documented_formulas():
    p = DEFAULT.params()
    ac = kernels.aero_constants(p)
    rng = np.random.default_rng(5)
    for _ in range(500):
        re = rng.uniform(0.2, 4.0) * aero.RE_CRISIS
        s = rng.uniform(0.0, 1.2)
        cd, lift_over_2s, _ = kernels.measured_coefficients(ac, re, s, 0.0, 0.0)
        assert cd == pytest.approx(aero.measured_drag_coefficient(re, s), rel=1e-12)
        if s > 0:
            assert 2 * s * lift_over_2s == pytest.approx(aero.measured_lift_coefficient(s),
                                                         rel=1e-12)


def test_the_crisis_moves_to_higher_speeds_in_thin_air():
    from physics.atmosphere import Conditions

    speeds = {}
    for name, altitude in (("sea", 0.0), ("la_paz", 3637.0)):
        s = DEFAULT.with_conditions(Conditions(altitude, 15.0, 0.5))
        v = aero.crisis_speed_mps(s.air_density_kg_m3, s.air_viscosity_pa_s, s.ball_radius_m)
        # The kernel's drag at that speed, for a ball without spin, is the crisis' midpoint.
        ax, _, _ = kernels.acceleration(s.params(), -v, 0.0, 0.0, 0.0, 0.0, 0.0)
        area = math.pi * s.ball_radius_m**2
        cd = ax * s.ball_mass_kg / (0.5 * s.air_density_kg_m3 * area * v * v)
        assert cd == pytest.approx(0.155 + 0.346 / 2, rel=1e-9)
        speeds[name] = v
    assert 11.5 < speeds["sea"] < 12.5  # Goff & Carre's 12.19 m/s for their smaller ball
    assert speeds["la_paz"] > speeds["sea"] + 5.0


def test_measured_air_slows_a_free_kick_more_and_curls_it_less_late():
    kick = from_launch_terms(LaunchTerms(25.0, 12.0, 0.0, 600.0, 90.0), (22.0, 0.0, 0.11),
                             (0.0, 0.0, 1.0))
    open_goal = dict(wall=None, t_max_s=3.0)
    paper = simulate(DEFAULT.replace(aero="paper", **open_goal), kick)
    measured = simulate(DEFAULT.replace(aero="measured", **open_goal), kick)
    # Three times the drag: it takes longer to reach the goal line and arrives slower.
    assert measured.t_s > paper.t_s
    assert np.linalg.norm(measured.velocities_mps[-1]) < np.linalg.norm(paper.velocities_mps[-1])
    # Spin about +z curls the ball to the kicker's left (-y) in both.
    assert paper.end_m[1] < 0 and measured.end_m[1] < 0


def test_the_paper_model_is_unchanged_bit_for_bit():
    """Flights recorded before the measured model existed (commit d90ff3e) still come
    out identical to the last bit: 300 kicks, Euler and RK4, with and without wind."""
    golden = np.load(GOLDEN)
    for method, dt in (("euler", 0.001), ("rk4", 0.01)):
        for wind in ((0.0, 0.0, 0.0), (4.0, -3.0, 0.5)):
            s = PAPER.replace(integrator=method, dt_s=dt, wind_mps=wind)
            r = fly_population(s.params(), golden["genes"])
            key = f"{method}_{'wind' if wind[0] else 'calm'}"
            assert np.array_equal(r.costs, golden[key + "_costs"])
            assert np.array_equal(r.ends_m, golden[key + "_ends"])
            assert np.array_equal(r.times_s, golden[key + "_times"])
            assert np.array_equal(r.outcomes, golden[key + "_outcomes"])
