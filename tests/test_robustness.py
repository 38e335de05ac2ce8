"""Player profiles, the Monte Carlo chance of scoring, and the forgiving solve."""

import json
import math

import numpy as np
import pytest

from physics.chance import CATEGORIES, evaluate, genes_from_terms, terms_array
from physics.kick import LaunchTerms, from_launch_terms
from physics.player import PlayerError, Scatter, from_dict, load_player, shipped_players
from physics.scenario import load
from physics.solvers import solve

DEFAULT = load("four-man")


def normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


@pytest.mark.parametrize("aim_deg, sd_deg", [(0.0, 8.0), (4.0, 6.0), (-9.0, 3.0)])
def test_p_goal_matches_the_normal_cdf_in_a_vacuum(aim_deg, sd_deg):
    """No air, no wall, scatter in azimuth alone: a ball struck 20 m straight out at
    the goal travels in a vertical plane and crosses the line at y = d tan(azimuth),
    so it scores exactly when |azimuth| < atan(w/2 / d) (point contact; its height
    stays inside the mouth over that range). P(goal) is then a difference of normal
    CDFs."""
    s = DEFAULT.replace(wall=None, keeper=None, air_density_kg_m3=0.0, contact="point",
                        ball_position_m=(20.0, 0.0, 0.11), target_m=(0.0, 0.0, 1.0))
    kick = from_launch_terms(LaunchTerms(25.0, 12.0, aim_deg, 0.0, 0.0), s.ball_position_m,
                             s.target_m)
    n = 20_000
    r = evaluate(s, kick, Scatter(azimuth_deg=sd_deg), n=n, seed=7)
    a = math.degrees(math.atan(s.goal_width_m / 2 / 20.0))
    exact = normal_cdf((a - aim_deg) / sd_deg) - normal_cdf((-a - aim_deg) / sd_deg)
    assert abs(r.p_goal - exact) < 4 * math.sqrt(exact * (1 - exact) / n)
    assert r.ci95[0] < exact < r.ci95[1]
    # Every miss goes wide: the height never leaves the mouth.
    assert r.shares["over"] == 0 and r.shares["short"] == 0 and r.shares["frame"] == 0
    assert r.shares["goal"] + r.shares["wide"] == pytest.approx(1.0)
    # All copies cross the line at the kick's height band, spread across y.
    e = r.ellipse
    assert e.semi_axes_m[0] > 10 * e.semi_axes_m[1]
    assert abs(e.angle_deg) < 3.0  # the spread lies along y (longer paths dip a little)


def test_a_report_is_repeatable_and_adds_up():
    kick = solve(DEFAULT, "default", seed=0).kick
    scatter = load_player("academy").scatter
    a = evaluate(DEFAULT, kick, scatter, n=500, seed=3)
    b = evaluate(DEFAULT, kick, scatter, n=500, seed=3)
    c = evaluate(DEFAULT, kick, scatter, n=500, seed=4)
    assert a.p_goal == b.p_goal and np.array_equal(a.crossings_m, b.crossings_m)
    assert not np.array_equal(a.crossings_m, c.crossings_m)
    assert sum(a.shares.values()) == pytest.approx(1.0)
    assert set(a.shares) == set(CATEGORIES)
    # Without scatter every copy is the kick itself, a ball that would score: P(goal)
    # is one less the keeper's chance of saving it (his save is a probability of his
    # margin), and this kick beats him by a distance.
    exact = evaluate(DEFAULT, kick, Scatter(), n=50, seed=0)
    assert exact.shares["goal"] + exact.shares["saved"] == pytest.approx(1.0)
    assert exact.p_goal > 0.99
    # The ellipse holds about 95 % of the crossing points.
    e = a.ellipse
    pts = a.crossings_m - np.array(e.center_m)
    c_, s_ = math.cos(math.radians(e.angle_deg)), math.sin(math.radians(e.angle_deg))
    u = pts[:, 0] * c_ + pts[:, 1] * s_
    v = -pts[:, 0] * s_ + pts[:, 1] * c_
    inside = np.mean((u / e.semi_axes_m[0]) ** 2 + (v / e.semi_axes_m[1]) ** 2 <= 1.0)
    assert 0.9 < inside < 0.99


def test_vectorised_terms_give_the_kick_back():
    for terms in (LaunchTerms(25, 16, -7, 600, 70, 5), LaunchTerms(31, 3, 12, 1000, -130, -20)):
        k = from_launch_terms(terms, DEFAULT.ball_position_m, DEFAULT.target_m)
        g = genes_from_terms(terms_array(k, DEFAULT), DEFAULT)[0]
        np.testing.assert_allclose(g, k.genes(), atol=1e-12)


def test_the_forgiving_kick_scores_more_often_than_the_needle():
    player = load_player("academy")
    s = player.for_scenario(DEFAULT)
    r = solve(s, "default", seed=0, objective="forgiving", player=player)
    # On held-out draws, shared by both kicks.
    assert r.robustness.seed == r.needle_robustness.seed
    # Against the league keeper (seed 0): 22.9 % against the needle's 12.5 %.
    assert r.robustness.p_goal > r.needle_robustness.p_goal + 0.08
    assert r.robustness.ci95[0] > r.needle_robustness.ci95[1]
    # It stays within the player's limits and puts no rifle spin on the ball.
    assert player.min_speed_mps <= r.kick.speed_mps <= player.max_speed_mps
    assert r.kick.spin_rad_s * 60 / (2 * math.pi) <= player.spin_rpm[1] + 1e-9
    assert abs(terms_array(r.kick, s)[5]) < 1e-6


def test_shipped_profiles_load_and_become_search_ranges():
    assert shipped_players() == ["academy", "elite", "league", "youth"]
    limits = [load_player(n).max_speed_mps for n in ("youth", "academy", "elite")]
    assert limits == sorted(limits)  # youth < academy < elite
    spreads = [load_player(n).scatter.speed_mps for n in ("elite", "academy", "youth")]
    assert spreads == sorted(spreads)
    elite = load_player("elite")
    b = elite.search(DEFAULT).bounds()
    assert tuple(b[0]) == (15.0, 32.0)
    assert b[4, 1] == pytest.approx(1100 * 2 * math.pi / 60)
    for n in shipped_players():
        assert "Vieira" in load_player(n).description or "Asai" in load_player(n).description


@pytest.mark.parametrize("change, field", [
    (lambda d: d["scatter"].update(speed_mps=-1.0), "scatter.speed_mps"),
    (lambda d: d["scatter"].update(tilt_deg="a lot"), "scatter.tilt_deg"),
    (lambda d: d["scatter"].update(wobble=1.0), "scatter.wobble"),
    (lambda d: d["limits"].update(max_speed_mps=0.0), "limits.max_speed_mps"),
    (lambda d: d["limits"].update(min_speed_mps=40.0), "limits.min_speed_mps"),
    (lambda d: d["limits"].update(spin_rpm=[500, 100]), "limits.spin_rpm"),
    (lambda d: d["limits"].update(spin_rpm=[-50, 100]), "limits.spin_rpm"),
    (lambda d: d.pop("limits"), "limits"),
])
def test_bad_profiles_are_named(change, field):
    data = json.loads(json.dumps(load_player("academy").to_json()))
    change(data)
    with pytest.raises(PlayerError, match=field.replace(".", r"\.")):
        from_dict(data)
