"""Kernels against independent references: the paper's Euler scheme, scipy's
DOP853, closed forms (vacuum flight) and signs (Magnus)."""

import math

import numpy as np
import pytest
import reference as ref
from scipy.integrate import solve_ivp

from physics.core import kernels
from physics.flight import fly_population, simulate
from physics.kick import Kick
from physics.scenario import load

PAPER = load("paper")
DEFAULT = load("default")


def random_kicks(scenario, n, seed, toward_goal=False):
    rng = np.random.default_rng(seed)
    b = scenario.search.bounds()
    g = rng.uniform(b[:, 0], b[:, 1], size=(n, 8))
    if toward_goal:  # aim roughly at the goal so that most flights reach the line
        to_goal = -np.array(scenario.ball_position_m[:2])
        to_goal /= np.linalg.norm(to_goal)
        g[:, 1:3] = to_goal + 0.25 * rng.uniform(-1, 1, size=(n, 2))
        g[:, 3] = rng.uniform(0.05, 0.35, size=n)
    return g


@pytest.mark.parametrize("re, cd", [
    (0.5, 48.0), (1.0, 24.0), (100.0, 24 / 100**0.646), (1e4, 0.5), (3e5, 0.5),
    (5e5, 0.000366 * 5e5**0.4275), (2e6, 0.000366 * 2e6**0.4275), (3e6, 0.18),
])
def test_chow_drag_coefficient_matches_the_paper_table(re, cd):
    assert kernels.chow_drag_coefficient(re) == pytest.approx(cd, rel=1e-14)


def test_incremental_power_is_exact_to_rounding():
    x0 = 4.5e5
    y0 = x0**0.4275
    for e in (-9e-3, -1e-3, 1e-6, 2e-3, 9e-3):
        x = x0 * (1 + e)
        assert kernels.power_near(x, 0.4275, x0, y0) == pytest.approx(x**0.4275, rel=2e-14)


VARIANTS = {
    "paper": PAPER,
    "sphere": PAPER.replace(contact="sphere", ball_position_m=(10.0, 20.0, 0.11)),
    "wind": PAPER.replace(wind_mps=(4.0, -3.0, 0.5)),
    "default-euler": DEFAULT.replace(integrator="euler", dt_s=0.001, keeper=None),
}


@pytest.mark.parametrize("name", VARIANTS)
def test_euler_reproduces_an_independent_implementation(name):
    s = VARIANTS[name]
    genes = random_kicks(s, 60, seed=3, toward_goal=True)
    outcomes = set()
    for g in genes:
        out, t, end = ref.euler_flight(s, g)
        f = simulate(s, Kick.from_genes(g), after_grass=False)  # the kernel's flight
        assert f.outcome == out
        assert f.t_s == pytest.approx(t, abs=1e-12)
        assert np.max(np.abs(f.end_m - end)) < 1e-9
        outcomes.add(out)
    assert len(outcomes) >= 2  # the sample reaches more than one kind of stop


def dop853_crossing(s, genes):
    """Where the ball's centre crosses x = 0, by DOP853 at rtol 1e-10 (or None)."""
    v, w = ref.kick_vectors(genes)
    c = s.ball_radius_m if s.contact == "sphere" else 0.0

    def plane(t, y):
        return y[0]

    def ground(t, y):
        return y[2] - c

    plane.terminal = ground.terminal = True
    plane.direction = ground.direction = -1
    sol = solve_ivp(ref.rhs(s, w), (0, s.t_max_s), np.concatenate([s.ball_position_m, v]),
                    method="DOP853", rtol=1e-10, atol=1e-12, events=[plane, ground])
    if len(sol.t_events[0]) == 0:
        return None
    return sol.t_events[0][0], sol.y_events[0][0][:3]


def open_goal(s):
    """No wall and a huge mouth: every crossing of x = 0 is a stop to compare."""
    return s.replace(wall=None, keeper=None, goal_width_m=400.0, goal_height_m=200.0,
                     target_m=(0, 0, 1.0),
                     t_max_s=3.0)


@pytest.mark.parametrize("base", ["paper", "default"])
@pytest.mark.parametrize("contact", ["point", "sphere"])
@pytest.mark.parametrize("wind", [(0.0, 0.0, 0.0), (3.0, -4.0, 0.5)])
def test_rk4_goal_line_crossing_within_1mm_of_dop853(base, contact, wind):
    s0 = PAPER if base == "paper" else DEFAULT
    s = open_goal(s0).replace(contact=contact, wind_mps=wind,
                              ball_position_m=s0.ball_position_m[:2] + (0.11,))
    rk4 = s.replace(integrator="rk4", dt_s=DEFAULT.dt_s)
    compared = 0
    for g in random_kicks(s, 60, seed=5, toward_goal=True):
        hit = dop853_crossing(s, g)
        if hit is None:
            continue
        t_ref, r_ref = hit
        f = simulate(rk4, Kick.from_genes(g))
        assert f.outcome == "goal"
        assert np.linalg.norm(f.end_m - r_ref) < 1e-3
        # No more force evaluations than the paper's scheme at dt = 1 ms.
        assert f.force_evaluations <= math.ceil(t_ref / 1e-3 - 1e-9)
        compared += 1
    assert compared >= 8


def test_euler_converges_to_dop853_at_first_order():
    s = open_goal(PAPER)
    g = np.array([40.0, -0.45, -0.9, 0.12, 80.0, 0.1, 0.2, 1.0])
    v, w = ref.kick_vectors(g)
    t_check = 0.4
    sol = solve_ivp(ref.rhs(s, w), (0, t_check), np.concatenate([s.ball_position_m, v]),
                    method="DOP853", rtol=1e-11, atol=1e-12)
    r_ref = sol.y[:3, -1]
    errors = []
    for dt in (2e-3, 1e-3, 5e-4):
        f = simulate(s.replace(dt_s=dt), Kick.from_genes(g))
        row = int(round(t_check / dt))
        assert f.times_s[row] == pytest.approx(t_check)
        errors.append(np.linalg.norm(f.positions_m[row] - r_ref))
    # Halving dt halves the error: the scheme is first order, as (3.1)-(3.2) are.
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.1)
    assert errors[1] / errors[2] == pytest.approx(2.0, rel=0.1)
    # And RK4 at the default step is far closer than Euler at 1 ms.
    f = simulate(s.replace(integrator="rk4", dt_s=0.01, t_max_s=t_check), Kick.from_genes(g))
    assert np.linalg.norm(f.end_m - r_ref) < 1e-6 < errors[1]


def test_vacuum_flight_is_a_parabola():
    s = PAPER.replace(air_density_kg_m3=0.0, wall=None, t_max_s=0.4,
                      integrator="rk4", dt_s=0.01)
    g = np.array([30.0, -0.6, -0.7, 0.4, 100.0, 0.0, 0.0, 1.0])
    f = simulate(s, Kick.from_genes(g))
    v0 = Kick.from_genes(g).velocity_mps
    r0 = np.array(s.ball_position_m)
    for t, r, v in zip(f.times_s, f.positions_m, f.velocities_mps, strict=True):
        expect = r0 + v0 * t + np.array([0, 0, -0.5 * 9.81 * t * t])
        assert np.allclose(r, expect, atol=1e-9)
        # Energy is conserved without air.
        energy = 0.5 * v @ v + 9.81 * r[2]
        assert energy == pytest.approx(0.5 * v0 @ v0 + 9.81 * r0[2], rel=1e-12)


def test_magnus_curls_a_ball_with_spin_up_to_the_kickers_left():
    # Ball flying along -x; spin about +z (counter-clockwise from above).
    ax, ay, az = kernels.acceleration(PAPER.params(), -25.0, 0.0, 0.0, 0.0, 0.0, 60.0)
    assert ay < 0  # the kicker faces -x, so his left is -y
    assert ax > 0  # drag opposes the motion
    assert az == pytest.approx(-9.81)
    # Backspin (axis to the kicker's right, +y) lifts.
    _, _, az_back = kernels.acceleration(PAPER.params(), -25.0, 0.0, 0.0, 0.0, 60.0, 0.0)
    assert az_back > -9.81


def test_batch_and_single_paths_agree_exactly():
    for s in (PAPER, DEFAULT):
        raw = random_kicks(s, 40, seed=8, toward_goal=True)
        kicks = [Kick.from_genes(g) for g in raw]
        batch = fly_population(s.params(), np.array([k.genes() for k in kicks]))
        for i, kick in enumerate(kicks):
            f = simulate(s, kick, after_grass=False)  # both stop at the first contact
            assert f.cost == batch.costs[i]
            assert f.outcome == ("goal", "wall", "ground", "net", "timeout")[batch.outcomes[i]]
            assert np.array_equal(f.end_m, batch.ends_m[i])


def test_rk4_does_not_miss_a_wall_corner_between_steps():
    # A straight fast flight (no air, no gravity) through the wall's top corner
    # region: both 10 ms step ends lie outside the box, the chord cuts it.
    s = PAPER.replace(air_density_kg_m3=0.0, gravity_mps2=0.0, integrator="rk4", dt_s=0.01,
                      ball_position_m=(10.0, 20.0, 1.95))
    wall = s.wall
    n = np.array(s.params()[[kernels.WALL_NX, kernels.WALL_NY]])
    t_dir = np.array([-n[1], n[0]])
    corner = np.array(wall.center_xy) + 0.2 * n + (wall.width_m / 2 - 0.02) * t_dir
    d = np.array([*corner, 1.95]) - np.array(s.ball_position_m)
    g = np.array([70.0, *d, 0.0, 0.0, 0.0, 1.0])
    assert simulate(s, Kick.from_genes(g)).outcome == "wall"


def test_spin_decay_slows_the_spin_exponentially():
    s = DEFAULT.replace(spin_decay_s=4.0)
    f = simulate(s, Kick.from_genes([27, -1, -0.02, 0.18, 60, 0, 0, 1]))
    spins = np.linalg.norm(f.spins_rad_s, axis=1)
    assert spins[-1] == pytest.approx(60 * math.exp(-f.t_s / 4.0), rel=1e-12)
