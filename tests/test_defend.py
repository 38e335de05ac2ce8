"""`freekick defend` (issue 33): the minimax over the defence. The Done-when test runs
the quick search from a poor set-up and measures both set-ups with `freekick solve
--objective forgiving`, independently of the search."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from physics.coaching import defend as D
from physics.pitch import WALL_DISTANCE_M
from physics.scenario import load

POOR = str(Path(__file__).parent / "data" / "defend_poor.json")


def run(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def wall_face_distance_m(s) -> float:
    """The nearest any point of the wall's mid-plane face comes to the ball."""
    w = s.wall
    bx, by, _ = s.ball_position_m
    normal = w.normal_rad((bx, by))
    tx, ty = -math.sin(normal), math.cos(normal)
    best = float("inf")
    for i in range(101):
        u = (i / 100 - 0.5) * w.width_m
        best = min(best, math.hypot(w.center_xy[0] + u * tx - bx, w.center_xy[1] + u * ty - by))
    return best


@pytest.mark.parametrize("ball", [(20.0, 0.0), (25.0, 9.0), (30.0, -4.0), (18.0, -12.0)])
def test_every_wall_the_search_places_stands_9_15_m_or_more(ball):
    s = load("default").replace(ball_position_m=(*ball, 0.11))
    for n in range(1, D.MAX_WALL_PLAYERS + 1):
        for post in (-1, 1):
            for outside in (-0.5, 0.25, 1.0, 2.5):
                d = D.Defence(n, post, outside, 0.75, 1.0)
                placed = D.apply(s, d)
                assert placed.wall.n_players == n
                assert wall_face_distance_m(placed) >= WALL_DISTANCE_M - 1e-9
    with pytest.raises(D.DefendError):
        D.Defence(4, -1, 0.25, 0.75, 1.0, wall_distance_m=9.0)
    with pytest.raises(D.DefendError):
        D.Settings(wall_distance_m=8.0)


def test_the_wall_covers_the_post_it_names_and_the_keeper_starts_where_told():
    s = load("default").replace(ball_position_m=(24.0, 6.0, 0.11))
    near = D.apply(s, D.Defence(3, 1, 0.25, 0.5, 1.2))
    far = D.apply(s, D.Defence(3, -1, 0.25, 0.5, 1.2))
    assert near.wall.center_xy[1] > far.wall.center_xy[1]
    assert D.wall_words(near).endswith("covering the near post")
    assert D.wall_words(far).endswith("covering the far post")
    # Shaded 0.5 m off the ball-to-centre line towards the side the wall leaves open.
    assert near.keeper.depth_m == 1.2
    assert near.keeper.offset_m == pytest.approx(6.0 * 1.2 / 24.0 - 0.5)
    assert D.apply(s, D.Defence(0, -1, 0.25, 0.5, 1.2)).wall is None


class FakeResult:
    def __init__(self, p, kick):
        from physics.chance import Robustness

        self.kick = kick
        self.robustness = Robustness(kick, 100, 0, p, (p - 0.01, p + 0.01), {}, None, None, None)


def test_the_search_recommends_the_defence_its_answers_score_least_against(monkeypatch):
    """With a stand-in solver whose P(goal) is a known bowl (least at a 3-man wall on the
    +y post, keeper shaded 1.35 m, 1.4 m off his line), the search walks to it."""
    from physics.keeper import start_y
    from physics.kick import Kick
    from physics.player import load_player

    base = load("default").replace(ball_position_m=(24.0, 6.0, 0.11))
    kick = Kick.from_genes([28.0, -0.98, 0.1, 0.15, 40.0, 0.0, 0.0, 1.0])
    monkeypatch.setattr(D, "evaluate", lambda *a, **k: FakeResult(0.0, kick).robustness)

    def fake_solve(s, method, seed, objective, player, **kw):
        n = 0 if s.wall is None else s.wall.n_players
        near = s.wall is not None and D.wall_words(s).endswith("near post")
        p = 0.2 + 0.03 * abs(n - 3) + (0.0 if near else 0.1)
        p += 0.05 * abs(s.keeper.depth_m - 1.42) + 0.02 * abs(start_y(s, s.keeper) + 0.1)
        return FakeResult(p, kick)

    report = D.search(base, load_player("elite"), D.Settings(max_wall=5), solver=fake_solve)
    rec = report.recommended.defence
    assert rec.wall_players == 3 and rec.wall_post == 1
    assert rec.keeper_depth_m == pytest.approx(1.42)
    assert report.recommended.p_goal <= min(a.p_goal for a in report.by_wall_size) + 1e-12
    assert [a.defence.wall_players for a in report.by_wall_size] == list(range(6))
    assert "3-man wall covering the near post" in report.sentence()


@pytest.mark.parametrize("args, words", [
    (["--wall-distance", "8"], "9.15"),
    (["--player", "nobody-at-all"], "nobody-at-all"),
    (["--max-wall", "9"], "--max-wall"),
    (["--scenario", str(Path(__file__).parent / "data" / "no-such.json")], "no-such"),
])
def test_bad_input_gets_one_line_and_exit_2(args, words):
    base = ["defend", "--scenario", POOR, "--player", "elite"]
    for i in range(0, len(args), 2):  # the test's flag replaces the base's
        if args[i] in base:
            j = base.index(args[i])
            del base[j:j + 2]
    out = run(*base, *args, timeout=120)
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1 and words in out.stderr, out.stderr
    assert out.stdout == ""


def test_a_ball_too_close_for_a_wall_is_refused_in_one_line(tmp_path):
    data = json.loads(Path(POOR).read_text())
    data["ball"]["position"] = [9.0, 0.0, 0.11]
    data["wall"] = None
    data["target"] = [0.0, -2.9, 2.0]
    path = tmp_path / "close.json"
    path.write_text(json.dumps(data))
    out = run("defend", "--scenario", str(path), "--player", "elite", timeout=120)
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert "9.15" in out.stderr


def test_from_a_poor_set_up_the_recommended_defence_cuts_the_best_kick(tmp_path):
    """Done when: the recommended defence cuts the elite taker's most forgiving kick to
    at most 0.7 of what it scores against the poor set-up, as `freekick solve
    --objective forgiving` measures both (the quick search, walls up to 4)."""
    out_file = tmp_path / "recommended.json"
    out = run("defend", "--scenario", POOR, "--player", "elite", "--quick", "--max-wall",
              "4", "--out", str(out_file), "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    rec = load(str(out_file))  # the --out scenario loads
    assert rec.ball_position_m == load(POOR).ball_position_m
    if rec.wall is not None:
        assert rec.wall.n_players <= 4
        assert wall_face_distance_m(rec) >= WALL_DISTANCE_M - 1e-9

    def forgiving(path):
        r = run("solve", "--scenario", path, "--player", "elite", "--objective", "forgiving",
                "--json")
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)["robustness"]["p_goal"]

    poor, better = forgiving(POOR), forgiving(str(out_file))
    assert better <= 0.7 * poor, (poor, better, summary["sentence"])
    assert summary["recommended"]["p_goal"] < summary["own"]["p_goal"]
    sizes = [row["players"] for row in summary["by_wall_size"]]
    assert sizes == list(range(5))


def test_the_scenarios_own_set_up_can_win(monkeypatch):
    """A stand-in solver that scores least against the scenario's own defence (the keeper
    with no offset set, the usual set-up): the search says to keep it."""
    from physics.kick import Kick
    from physics.player import load_player

    base = load("default")
    kick = Kick.from_genes([28.0, -0.98, 0.1, 0.15, 40.0, 0.0, 0.0, 1.0])
    monkeypatch.setattr(D, "evaluate", lambda *a, **k: FakeResult(0.0, kick).robustness)

    def fake_solve(s, method, seed, objective, player, **kw):
        return FakeResult(0.1 if s.keeper.offset_m is None else 0.3, kick)

    report = D.search(base, load_player("elite"), D.Settings(max_wall=6, refine=1),
                      solver=fake_solve)
    assert report.recommended.defence is None and report.scenario == base
    assert report.sentence().startswith("keep your set-up")
    assert json.dumps(report.to_json())
