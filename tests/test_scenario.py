"""Scenario files: the shipped ones, and bad input named by field."""

import copy
import json

import pytest

from physics.scenario import ScenarioError, from_dict, load, shipped_names

PAPER_JSON = json.loads(open("assets/scenarios/paper.json").read())


def test_shipped_paper_scenario_is_the_shared_one():
    shared = "../shared/scenarios/paper.json"
    try:
        with open(shared) as fh:
            assert json.load(fh) == PAPER_JSON
    except FileNotFoundError:
        pytest.skip("shared/ is not beside this checkout")


def test_shipped_scenarios_load():
    assert {"paper", "default"} <= set(shipped_names())
    paper = load("paper")
    assert paper.integrator == "euler" and paper.dt_s == 0.001 and paper.contact == "point"
    default = load("default")
    assert default.contact == "sphere"
    assert default.ball_position_m[2] == default.ball_radius_m
    # The old default's four-man wall stands 9.15 m from the ball.
    four = load("four-man")
    bx, by, _ = four.ball_position_m
    cx, cy = four.wall.center_xy
    assert ((bx - cx) ** 2 + (by - cy) ** 2) ** 0.5 == pytest.approx(9.15, abs=0.01)
    assert four.wall.players == 4
    # The default is the league set piece: six men, none of them nearer than the law's
    # 9.15 m, the keeper the fitted league one (docs/realism.md).
    assert default.wall.players == 6 and default.keeper.profile.name == "league"
    assert default.ball_position_m[:2] == (22.0, 0.0)
    w = default.wall
    import math

    ux, uy = math.cos(w.normal_rad((22.0, 0.0))), math.sin(w.normal_rad((22.0, 0.0)))
    face = abs((22.0 - w.center_xy[0]) * ux + (0.0 - w.center_xy[1]) * uy)
    assert face >= 9.15


def mutate(path, value):
    data = copy.deepcopy(PAPER_JSON)
    node = data
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[k]
    if value is KeyError:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return data


@pytest.mark.parametrize("path, value, words", [
    ("ball.mass", KeyError, "missing field 'ball.mass'"),
    ("ball.mass", "heavy", "'ball.mass' must be a number"),
    ("ball.mass", 0.0, "'ball.mass' must lie in"),
    ("ball.radius", -0.1, "'ball.radius' must lie in"),
    ("ball.position", [10, 20], "'ball.position' must be a list of 3"),
    ("integrator.dt", 0.0, "'integrator.dt' must lie in"),
    ("integrator.dt", float("nan"), "'integrator.dt' must be a finite number"),
    ("t_max", float("inf"), "'t_max' must be a finite number"),
    ("t_max", -1.0, "'t_max' must lie in (0, 30] s"),
    ("target", [0.0, -5.0, 2.3], "'target'"),
    ("target", [0.0, 0.0, 3.0], "outside the goal mouth"),
    ("wall.center", [10.0, 20.0], "'wall"),
    ("wall.center", [0.1, 0.0], "overlaps the goal"),
    ("integrator.method", "leapfrog", "'integrator.method' is unknown"),
    ("contact", "edge", "'contact'"),
    ("search.speed", [70.0, 30.0], "'search.speed' is an inverted range"),
    ("ga.parents", 30, "'ga.parents'"),
    ("ga.new", -1, "'ga.new' must lie in 0-"),
    ("ga.generations", 0, "'ga.generations' must lie in 1-100,000"),
])
def test_bad_scenarios_name_the_field(path, value, words):
    with pytest.raises(ScenarioError, match=words.replace("(", r"\(")):
        from_dict(mutate(path, value))


def test_unknown_name_lists_the_shipped_ones(tmp_path):
    with pytest.raises(ScenarioError, match="shipped: default, four-man, paper"):
        load("nowhere")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ScenarioError, match="not valid JSON"):
        load(str(bad))


def test_round_trip_through_json(tmp_path):
    s = load("default")
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(s.to_json()))
    assert load(str(path)) == s
