"""The goalkeeper and the jumping wall: saves, beaten keepers, monotone reach, the
wall's occlusion, the jump, bit-for-bit flights without a keeper, bad input."""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics import keeper as K
from physics.chance import evaluate, line_params
from physics.core import layout as L
from physics.flight import fly_population, simulate, simulate_params
from physics.kick import Kick, LaunchTerms, from_launch_terms
from physics.player import load_player
from physics.scenario import ScenarioError, from_dict, load
from physics.solvers import solve

DEFAULT = load("four-man")
ELITE = K.load_profile("elite")


def open_goal(ball=(20.0, 0.0, 0.11), keeper=None, wall=None):
    """The default scenario's air and ball, from `ball`, with the wall and keeper given."""
    return DEFAULT.replace(ball_position_m=ball, wall=wall, keeper=keeper,
                           target_m=(0.0, 0.0, 1.0))


def straight_kick(s, aim_yz, speed_mps):
    """A kick without spin aimed by the flight itself (a few secant steps in launch
    angle and azimuth) so that it crosses the goal line at aim_yz."""
    s_aim = s.replace(target_m=(0.0, aim_yz[0], aim_yz[1]))
    launch, azimuth = 5.0, 0.0
    for _ in range(30):
        k = from_launch_terms(LaunchTerms(speed_mps, launch, azimuth, 0.0, 0.0),
                              s_aim.ball_position_m, s_aim.target_m)
        f = simulate_params(line_params(s_aim), k)  # stopped where it crosses the line
        dz = aim_yz[1] - f.end_m[2]
        dy = aim_yz[0] - f.end_m[1]
        if abs(dz) < 0.005 and abs(dy) < 0.005:
            return k
        launch += math.degrees(dz / s.ball_position_m[0])
        azimuth += math.degrees(-dy / s.ball_position_m[0])  # positive: the kicker's left, -y
    return k


def test_a_ball_struck_at_the_keeper_is_saved():
    s = open_goal(keeper=K.Keeper(ELITE, depth_m=1.0, offset_m=0.0))
    kick = straight_kick(s, (0.0, 1.0), 20.0)
    f = simulate(s, kick)
    assert f.outcome == "saved"
    assert simulate(s.replace(keeper=None), kick).outcome == "goal"
    assert f.cost == pytest.approx(simulate(s.replace(keeper=None), kick).cost + 1.0)


def test_a_fast_kick_into_the_top_corner_beats_a_central_keeper():
    slow = dataclasses.replace(ELITE, reaction_s=0.25)
    s = open_goal(keeper=K.Keeper(slow, depth_m=1.0, offset_m=0.0))
    kick = straight_kick(s, (3.3, 2.15), 30.0)
    f = simulate(s, kick)
    assert f.outcome == "goal", f.end_m
    # ... and the same kick at the keeper's chest is saved: the rule is not "never".
    assert simulate(s, straight_kick(s, (0.4, 1.2), 30.0)).outcome == "saved"


def test_the_occlusion_delay_applies_only_when_the_wall_hides_the_ball():
    wall = DEFAULT.wall
    hidden = K.setup(DEFAULT, DEFAULT.keeper)
    pr = DEFAULT.keeper.profile
    assert hidden.hidden and hidden.onset_s == pytest.approx(
        pr.reaction_s + pr.occlusion_delay_s)
    # The same wall moved 4 m to the side no longer stands between his eyes and the ball.
    aside = DEFAULT.replace(wall=dataclasses.replace(
        wall, center_xy=(wall.center_xy[0], wall.center_xy[1] - 4.0)))
    clear = K.setup(aside, aside.keeper)
    assert not clear.hidden and clear.onset_s == pytest.approx(pr.reaction_s)
    # Nor does a wall that is lower than the line of sight.
    low = DEFAULT.replace(wall=dataclasses.replace(wall, height_m=0.3, jump_m=0.0))
    assert not K.setup(low, low.keeper).hidden


def test_the_jump_catches_a_kick_that_clears_the_standing_wall_by_10_cm():
    wall = DEFAULT.wall
    standing = dataclasses.replace(wall, jump_m=0.0)
    s = DEFAULT.replace(wall=standing, keeper=None)
    # Search a launch angle whose flight passes the wall's top 10 cm clear.
    p = s.params()
    kernels_top = standing.height_m + s.ball_radius_m
    best = None
    for launch in np.linspace(8.0, 20.0, 241):
        k = from_launch_terms(LaunchTerms(26.0, launch, 0.0, 0.0, 0.0), s.ball_position_m,
                              (0.0, wall.center_xy[1] * 22 / 9.14, 1.0))
        f = simulate(s, k)
        if f.outcome == "wall":
            continue
        # Height of the ball's centre where it passes the wall's plane.
        x = f.positions_m[:, 0]
        i = int(np.argmax(x < wall.center_xy[0]))
        clearance = f.positions_m[i, 2] - kernels_top
        if 0.08 <= clearance <= 0.12:
            best = k
            break
    assert best is not None
    assert p[L.WALL_JUMP_M] == 0.0
    jumping = s.replace(wall=dataclasses.replace(wall, jump_m=0.3))
    assert simulate(jumping, best).outcome == "wall"
    assert simulate(s, best).outcome != "wall"


def test_a_jumping_wall_lets_a_ball_under_it():
    from physics.core.kernels import wall_top

    p = DEFAULT.params()
    duration = DEFAULT.wall.jump_duration_s
    assert duration == pytest.approx(2 * math.sqrt(2 * 0.3 / 9.81))
    assert wall_top(p, 0.0) == DEFAULT.wall.height_m
    assert wall_top(p, duration / 2) == pytest.approx(DEFAULT.wall.height_m + 0.3)
    assert wall_top(p, duration + 0.1) == DEFAULT.wall.height_m


def test_without_a_keeper_the_kernel_flights_are_unchanged():
    """The keeper judges after the flight: the kernels' numbers are the same with
    him, without him, and for the paper's scenario (recorded flights: test_aero)."""
    rng = np.random.default_rng(0)
    genes = DEFAULT.search.bounds()[:, 0] + rng.random((64, 8)) * np.ptp(
        DEFAULT.search.bounds(), axis=1)
    a = fly_population(DEFAULT.params(), genes)
    b = fly_population(DEFAULT.replace(keeper=None).params(), genes)
    assert np.array_equal(a.costs, b.costs) and np.array_equal(a.ends_m, b.ends_m)
    assert load("paper").keeper is None
    r = solve(load("paper"), "default", seed=0)
    assert r.outcome == "goal"


@settings(max_examples=40, deadline=None)
@given(y=st.floats(-3.5, 3.5), z=st.floats(0.1, 2.3), t=st.floats(0.3, 1.5),
       dt=st.floats(0.0, 0.5), dreact=st.floats(0.0, 0.3))
def test_a_later_keeper_never_saves_more(y, z, t, dt, dreact):
    # For a keeper who reads the true path. One who steers by the ball's current
    # heading can gain by starting later against a curler, whose early heading
    # misleads him (tests/test_tracking.py).
    reads = 1.0
    s = DEFAULT
    genes = np.array([[25.0, -1.0, -0.05, 0.1, 50.0, 0.0, 0.0, 1.0]])
    ends = np.array([[0.0, y, z]])
    vel = np.array([[-24.0, -1.0, 0.0]])
    ok = np.array([True])

    def margin(profile, time_s):
        st_ = K.setup(s, K.Keeper(profile, reads_curve=reads))
        return K.judge(st_, s, genes, ok, ends, np.array([time_s]), vel).margin_m[0]

    base = margin(ELITE, t)
    # (An earlier ball is no longer the same ball here: its path is rebuilt from the
    # strike to the same end in less time, so it bends differently on the way.)
    later = dataclasses.replace(ELITE, reaction_s=ELITE.reaction_s + dreact)
    # He steers to where the ball crosses his plane and is judged there and at the
    # line: one who has long got there may end a centimetre either way of the line's
    # point (a ball a metre inside his reach), so 2 cm of slack.
    assert margin(later, t) <= base + 0.02


def test_p_goal_does_not_fall_with_a_slower_keeper():
    player = load_player("academy")
    s = player.for_scenario(DEFAULT)
    kick = Kick.from_genes(solve(s, "default", seed=0).kick.genes())
    ps = []
    for reaction in (0.1, 0.4, 0.7, 1.0):
        # He reads the true path, so that only his timing changes.
        k = K.Keeper(dataclasses.replace(ELITE, reaction_s=reaction), offset_m=-0.5,
                     reads_curve=1.0)
        ps.append(evaluate(s.replace(keeper=k), kick, player.scatter, 1000, 0).p_goal)
    assert ps == sorted(ps) and ps[0] < ps[-1]


def test_the_forgiving_kick_does_not_aim_at_the_keeper():
    player = load_player("academy")
    s = player.for_scenario(DEFAULT)
    r = solve(s, "default", seed=0, objective="forgiving", player=player)
    start = K.setup(s, s.keeper).start_xyz_m
    assert abs(r.flight.end_m[1] - start[1]) >= 1.5
    assert r.robustness.keeper["profile"] == "league"
    assert "saved" in r.robustness.shares
    # Against a keeper the chance is lower than into an empty goal, for the same kick.
    empty = evaluate(s.replace(keeper=None), r.kick, player.scatter, 2000,
                     r.robustness.seed)
    assert empty.p_goal >= r.robustness.p_goal


@pytest.mark.parametrize("block, field", [
    ({"profile": "elite", "depth_m": -0.5}, "keeper.depth_m"),  # behind the line
    ({"profile": "elite", "depth_m": 9.0}, "keeper.depth_m"),  # out of the goal area
    ({"profile": "elite", "offset_m": 5.0}, "keeper.offset_m"),  # beside the goal
    ({"profile": "elite", "depth": 1.0}, "keeper.depth"),
    ({"profile": "superman"}, "superman"),
    ({"profile": {**ELITE.to_json(), "reaction_s": -0.1}}, "keeper.profile.reaction_s"),
    ({"profile": {**ELITE.to_json(), "arm_reach_m": -1}}, "keeper.profile.arm_reach_m"),
])
def test_bad_keepers_are_named(block, field):
    data = json.loads(json.dumps(DEFAULT.to_json()))
    data["keeper"] = block
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        from_dict(data)


def run(*args):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_keeper_flag_and_json(tmp_path):
    kick = ",".join(str(g) for g in solve(DEFAULT, "default", seed=0).kick.genes())
    out = run("robustness", "--player", "academy", "--kick", kick, "--keeper", "youth",
              "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["keeper"]["profile"] == "youth" and "saved" in data["shares"]
    none = json.loads(run("robustness", "--player", "academy", "--kick", kick, "--keeper",
                          "none", "--json").stdout)
    assert none["keeper"] is None and none["shares"]["saved"] == 0.0
    bad = tmp_path / "k.json"
    bad.write_text(json.dumps({**ELITE.to_json(), "dive_speed_mps": "fast"}))
    for arg in ("superman", str(bad)):
        out = run("simulate", "--kick", kick, "--keeper", arg)
        assert out.returncode == 2
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and "--keeper" in lines[0] and "Traceback" not in out.stderr
