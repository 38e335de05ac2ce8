"""The twin against real free kicks (physics/realism/): the data as published,
the fit's machinery (it recovers what it was given), and the commands a club
analyst runs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from physics import keeper as K
from physics.player import Scatter
from physics.realism import data as D
from physics.realism import fit as F
from physics.realism import freeze, league
from physics.realism import population as P
from physics.scenario import load


def run(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


# --------------------------------------------------------------------------- the data


def test_the_shipped_shots_are_the_published_ones():
    shots = D.league_shots()
    assert len(shots) == 1003
    # assets/realism/README.md: 73 goals, 226 saved, 322 blocked, 335 off target, 47 post.
    assert shots.counts().tolist() == [73, 226, 322, 335, 47]
    assert sum(t.startswith("Lionel") for t in shots.taker) == 211
    # Our angle the goal subtends agrees with the file's own column.
    import csv

    rows = list(csv.DictReader(open(D.SHOTS_CSV, encoding="utf-8")))
    assert np.allclose(shots.angle_deg, [float(r["angle_deg"]) for r in rows], atol=0.02)


def test_the_freeze_frames_show_a_wall_and_a_keeper_where_teams_put_them():
    setups = freeze.read_setups()
    assert len(setups) == 17
    for u in setups:
        assert 0.0 < u.keeper_depth_m < 2.5 and abs(u.keeper_across_m) < 3.66
        assert 6.5 < u.wall_nearest_m < 12.0 and u.wall_players >= 2
    s = freeze.summary(setups)
    assert 8.5 < s["wall_nearest_m"]["median"] < 10.5
    # League walls stand looser than shoulder to shoulder and reach beyond the
    # post's line by more than half a body (docs/realism.md: 0.80 m and 0.80 m).
    assert 0.6 < s["wall_spacing_m"]["median"] < 1.0
    assert 0.5 < s["wall_outside_post_m"]["median"] < 1.5
    assert s["wall_spacing_m"]["walls"] >= 12


def test_a_wall_read_from_its_players_has_their_spacing_and_outer_edge():
    # Three men 0.7 m apart across a central ball's line to the -y post, the outer
    # one 0.5 m outside it: the shape comes back from their positions.
    ball = (20.0, 0.0)
    post = np.array([0.0, -3.66])
    u = (post - ball) / np.linalg.norm(post - ball)
    out = np.array([u[1], -u[0]])  # away from the goal's middle at the -y post
    if out[1] > 0:
        out = -out
    at = np.array(ball) + 9.4 * u
    players = [tuple(at + k * out) for k in (0.5 - 1.4, 0.5 - 0.7, 0.5)]
    spacing, outside = freeze.wall_shape(ball, players)
    assert spacing == pytest.approx(0.7, abs=1e-9)
    assert outside == pytest.approx(0.5 + freeze.HALF_BODY_M, abs=1e-9)
    assert freeze.wall_shape(ball, players[:2]) == (None, None)


def test_bad_rows_get_one_line_each_and_the_good_ones_are_kept():
    text = ("id,lateral_m,distance_m,outcome\n"
            "1,0,22,Goal\n"
            "2,abc,22,Goal\n"
            "3,0,99,Saved\n"
            "1,0,25,Saved\n"
            "4,0,3,Blocked\n"
            "5,nan,20,Post\n"
            "6,5,25,Scored\n"
            "7,-5,25,Off T\n")
    shots, skipped = D.parse(text, need_outcome=True)
    assert shots.ids == ("1", "7")
    assert shots.outcome.tolist() == [D.GOAL, D.OFF_TARGET]
    assert len(skipped) == 6
    assert [s.split(":")[0] for s in skipped] == [f"line {n}" for n in (3, 4, 5, 6, 7, 8)]
    assert "lateral_m" in skipped[0] and "[0, 60]" in skipped[1] and "twice" in skipped[2]
    with pytest.raises(D.ShotsError, match="lacks column"):
        D.parse("id,distance_m\n1,20\n")
    # A prediction does not need the outcome: an unknown one leaves the row standing.
    shots, skipped = D.parse(text, need_outcome=False)
    assert "6" in shots.ids and len(skipped) == 5


def test_a_shots_file_names_lines_of_the_file_and_refuses_doubled_columns_and_extra_cells():
    # A quoted id over two lines: the next row's line number counts lines, not rows.
    text = ('id,lateral_m,distance_m,outcome\n"1",0,22,Goal\n"2\nx",0,22,Goal\n'
            "3,0,22,Goal,extra\n4,1,25,Saved\n")
    shots, skipped = D.parse(text, need_outcome=True)
    assert shots.ids == ("1", "2\nx", "4")
    assert skipped == ["line 5: 5 cells where the header names 4; skipped"]
    with pytest.raises(D.ShotsError, match="'distance_m' twice"):
        D.parse("id,lateral_m,distance_m,distance_m\n1,0,22,23\n")


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=400))
def test_any_text_is_read_or_refused_in_one_line(text):
    try:
        shots, skipped = D.parse("id,lateral_m,distance_m,outcome\n" + text)
    except D.ShotsError as e:
        assert "\n" not in str(e)
        return
    assert np.all(np.isfinite(shots.distance_m)) and np.all(np.isfinite(shots.lateral_m))
    assert all("\n" not in s for s in skipped)


# --------------------------------------------------------------------------- the model


def test_the_grid_weights_are_a_partition_and_the_model_is_left_right_symmetric():
    g = P.Grid((16.0, 20.0, 30.0), (0.0, 5.0, 10.0), [], np.zeros((0, 4, 8)))
    w, idx = P.interpolation(g, np.array([17.0, 25.0, 25.0, 50.0]),
                             np.array([2.0, 7.0, -7.0, 40.0]))
    assert np.allclose(w.sum(axis=1), 1.0) and np.all(w >= 0)
    assert np.array_equal(idx[1], idx[2]) and np.allclose(w[1], w[2])


@pytest.fixture(scope="module")
def small_grid():
    body = K.load_profile("league")
    wall = P.LeagueWall(9.4, 0.35, 6, 4, 3, spacing_m=0.8, outside_post_m=0.8)
    return P.build_grid(load("four-man"), wall, K.Keeper(body, depth_m=0.8),
                        distances_m=(20.0, 28.0), across_m=(0.0, 10.0)), body


def shares(grid, flown, body, weights=None):
    """(5,) outcome shares over every spot and candidate."""
    fine = P.fine_probs(flown, P.margins(grid, flown, body), body, weights)
    return P.fold(fine).mean(axis=(0, 1))


def test_reweighted_copies_agree_with_copies_flown_under_the_narrower_scatter(small_grid):
    # Importance sampling is only worth its speed if it gives what flying gives.
    grid, body = small_grid
    target = P.PROPOSAL.scaled(0.6)
    wide = P.fly_grid(grid, P.PROPOSAL, 3000, seed=1)
    w = P.importance_weights(wide, target)
    flown = P.fly_grid(grid, target, 3000, seed=2)
    a = P.fine_probs(wide, P.margins(grid, wide, body), body, w)
    b = P.fine_probs(flown, P.margins(grid, flown, body), body)
    # Every candidate's five shares within Monte Carlo error (a few points).
    assert np.max(np.abs(P.fold(a) - P.fold(b))) < 0.06
    assert np.allclose(w.sum(axis=-1), 1.0) and np.all(w >= 0)
    with pytest.raises(ValueError, match="positive"):
        P.importance_weights(wide, Scatter(1.0, 1.0, 1.0, 0.0, 10.0, spin_fraction=0.0))


def test_a_wall_that_reaches_higher_blocks_more_and_lets_fewer_over(small_grid):
    # The same kicks, chosen against the standing wall, flown at a wall 0.4 m taller.
    grid, body = small_grid
    sc = P.PROPOSAL.scaled(0.5)
    low, high = (shares(grid, P.fly_grid(grid, sc, 300, reach_m=r), body) for r in (0.0, 0.4))
    assert high[D.BLOCKED] > low[D.BLOCKED] + 0.02
    assert high[D.GOAL] + high[D.SAVED] < low[D.GOAL] + low[D.SAVED]


def test_a_wider_scatter_scores_less_and_misses_more(small_grid):
    grid, body = small_grid
    tight, loose = (shares(grid, P.fly_grid(grid, P.PROPOSAL.scaled(f), 300), body)
                    for f in (0.3, 1.0))
    assert loose[D.GOAL] < tight[D.GOAL]
    assert loose[D.OFF_TARGET] > tight[D.OFF_TARGET]
    for sh in (tight, loose):
        assert sh.sum() == pytest.approx(1.0)


def test_a_softer_keeper_saves_less_at_the_edge_of_his_reach_and_never_more_than_1_minus_fumble():
    import dataclasses

    body = K.load_profile("league")
    hard = dataclasses.replace(body, save_sigma_m=0.0, fumble=0.0)
    soft = dataclasses.replace(body, save_sigma_m=0.5, fumble=0.05)
    m = np.linspace(-2.0, 2.0, 41)
    assert np.array_equal(hard.save_probability(m), (m > 0).astype(float))
    p = soft.save_probability(m)
    assert np.all(np.diff(p) >= 0) and p.max() <= 0.95 + 1e-12
    assert soft.save_probability(0.0) == pytest.approx(0.475)
    # A ball 0.5 m outside his reach is still saved sometimes; one 0.5 m inside not always.
    assert 0.1 < soft.save_probability(-0.5) < 0.2 < 0.75 < soft.save_probability(0.5) < 0.85


def test_a_real_shots_end_point_names_its_side_of_the_goal():
    # From 10 m to the right the wall covers the right post (+y): a goal at y = +2.8
    # is on the wall's side; from the middle the sides fold; over is over the bar.
    shots = D.Shots(("a", "b", "c", "d", "e"), ("x",) * 5,
                    np.array([10.0, 10.0, 0.5, 10.0, -10.0]), np.full(5, 22.0),
                    np.array([D.GOAL, D.SAVED, D.GOAL, D.OFF_TARGET, D.OFF_TARGET]),
                    ("",) * 5, np.array([2.8, 0.3, -2.8, 1.0, -5.0]),
                    np.array([1.5, 1.0, 2.0, 3.5, 1.0]))
    m = P.shot_mask(shots)
    names = [tuple(P.FINE[i] for i in np.flatnonzero(row)) for row in m]
    assert names == [("goal_wall_post_high",), ("saved_middle",),
                     ("goal_wall_post_high", "goal_keeper_post_high"), ("over",), ("wide_wall",)]
    five = P.shot_mask(shots, fine=False)
    assert np.array_equal(np.argmax(P.fold(five), axis=1), shots.outcome)


def test_the_fit_recovers_the_scatter_and_keeper_it_was_given(small_grid):
    # Shots drawn from the model at known terms: maximum likelihood finds them again.
    grid, body = small_grid
    kg = F.KeeperGrid(reaction_s=(0.2, 0.4), gain_per_s=(4.0,), wall_reach_m=(0.0,),
                      shade_m=(0.75,))
    model = F.Model.fly(grid, body, 300, seed=3, keeper_grid=kg)
    truth = F.Terms(speed_mps=2.0, launch_deg=2.4, azimuth_deg=3.0, spin_fraction=0.3,
                    save_sigma_m=0.4, fumble=0.05)
    point = model.points[1]  # reaction 0.4
    choice = P.even_choice()
    spot = P.mix(model.spot_fine(truth, point), choice, model.zones)
    rng = np.random.default_rng(1)
    n = 4000
    at = rng.integers(0, grid.n_spots, n)
    d = np.array([grid.scenarios[i].ball_position_m[0] for i in at])
    a = np.array([grid.scenarios[i].ball_position_m[1] for i in at])
    fine = np.array([rng.choice(P.N_FINE, p=spot[i] / spot[i].sum()) for i in at])
    outcome = P.FINE_TO_CLASS[fine]
    shots = D.Shots(tuple(str(i) for i in range(n)), ("x",) * n, a, d, outcome, ("",) * n)
    w, idx = P.interpolation(grid, d, a)
    data = F.Data(shots, w, idx, np.eye(P.N_FINE)[fine], P.shot_mask(shots, fine=False))
    result = F.fit(model, data, max_evaluations=250)
    assert result.point == point
    assert result.terms.launch_deg == pytest.approx(2.4, rel=0.25)
    assert result.terms.save_sigma_m == pytest.approx(0.4, rel=0.5)
    assert result.log_likelihood >= F.log_likelihood(model, data, truth, point)[0] - 1.0


# --------------------------------------------------------------------------- the league


def test_the_league_fit_is_whole_and_a_league_taker_scores_less_from_further():
    fit = league.load_fit()
    probs = league.league_spot_probs(fit)
    assert np.allclose(probs.sum(axis=1), 1.0, atol=1e-3)
    p = league.league_probs(np.array([18.0, 24.0, 34.0]), np.zeros(3), fit)[:, D.GOAL]
    assert p[0] > p[2] and p[1] > p[2]
    # The fitted keeper moves within the onsets measured for real keepers (docs/realism.md).
    keeper = league.league_keeper(fit).profile
    assert 0.1 <= keeper.reaction_s <= 0.5
    choice = league.choice(fit)
    assert choice.shape == (len(P.ZONES), len(P.KICK_TYPES))
    assert np.allclose(choice.sum(axis=1), 1.0)


def test_the_shipped_league_keeper_is_the_fitted_one():
    # The fit's record rebuilds the keeper that ships: every fitted term, on the
    # league body (it reads none of the curve, as the fit assumed).
    fit = league.load_fit()
    shipped = K.load_profile("league")
    rec = fit["fit"]
    for key, value in rec["keeper"].items():
        assert getattr(shipped, key) == pytest.approx(value), key
    assert shipped.save_sigma_m == pytest.approx(rec["terms"]["save_sigma_m"], abs=1e-4)
    assert shipped.fumble == pytest.approx(rec["terms"]["fumble"], abs=1e-4)
    assert shipped.reads_curve == 0.0
    # And the shipped league taker is the fitted scatter.
    from physics.player import load_player

    taker = load_player("league").scatter
    for key in ("speed_mps", "launch_deg", "azimuth_deg", "spin_fraction"):
        assert getattr(taker, key) == pytest.approx(rec["terms"][key], abs=2e-3), key


def test_a_miss_is_named_over_wide_or_short_and_ends_at_the_line():
    from physics.flight import simulate
    from physics.kick import Kick

    s = load("four-man").replace(wall=None, keeper=None)
    over = simulate(s, Kick.from_genes([30, -0.95, 0, 0.31, 0, 0, 1, 0]))
    assert over.outcome == "over" and over.end_m[0] == pytest.approx(0.0, abs=1e-6)
    assert over.end_m[2] > s.goal_height_m
    wide = simulate(s, Kick.from_genes([30, -0.95, 0.3, 0.1, 0, 0, 1, 0]))
    assert wide.outcome == "wide" and abs(wide.end_m[1]) > s.goal_width_m / 2
    assert wide.end_m[0] == pytest.approx(0.0, abs=1e-6) and wide.carry_m is not None
    assert wide.carry_m < wide.total_m
    short = simulate(s, Kick.from_genes([6, -0.99, 0, 0.05, 0, 0, 1, 0]))
    assert short.outcome == "short" and short.end_m[0] > 0.5


def shots_file(tmp_path, rows, name="shots.csv"):
    path = tmp_path / name
    path.write_text("id,lateral_m,distance_m,outcome\n" + "".join(rows), encoding="utf-8")
    return path


def test_predict_gives_five_chances_summing_to_one_and_lists_bad_rows(tmp_path):
    path = shots_file(tmp_path, ["a,0,18,\n", "b,0,34,\n", "c,12,22,\n", "d,x,20,\n",
                                 "e,0,500,\n"])
    out = run("predict", "--shots", str(path), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert [r["id"] for r in data["shots"]] == ["a", "b", "c"]
    for r in data["shots"]:
        ps = [r[f"p_{c}"] for c in D.CLASSES]
        assert all(0 <= v <= 1 for v in ps) and sum(ps) == pytest.approx(1.0, abs=1e-6)
    assert data["shots"][0]["p_goal"] > data["shots"][1]["p_goal"]
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 2 and "line 5" in lines[0] and "line 6" in lines[1]


def test_predict_refuses_a_file_it_cannot_use_in_one_line(tmp_path):
    for text, words in (("id,distance_m\n1,20\n", "lacks column"),
                        ("id,lateral_m,distance_m\nx,y,z\n", "no usable shot")):
        path = tmp_path / "bad.csv"
        path.write_text(text, encoding="utf-8")
        out = run("predict", "--shots", str(path))
        assert out.returncode == 2 and words in out.stderr
        assert len(out.stderr.strip().splitlines()) <= 2
    out = run("predict", "--shots", str(tmp_path / "missing.csv"))
    assert out.returncode == 2 and "no such file" in out.stderr


def test_calibrate_finds_a_taker_who_scores_tighter_than_one_who_misses(tmp_path):
    spots = [(0, 20), (4, 22), (-6, 24), (8, 26), (0, 28)] * 6
    good = shots_file(tmp_path, [f"{i},{y},{x},{'Goal' if i % 2 else 'Saved'}\n"
                                 for i, (y, x) in enumerate(spots)], "good.csv")
    bad = shots_file(tmp_path, [f"{i},{y},{x},Off T\n" for i, (y, x) in enumerate(spots)],
                     "bad.csv")
    scales = []
    for src in (good, bad):
        out_json = tmp_path / f"{src.stem}.json"
        out = run("calibrate", "--shots", str(src), "--out", str(out_json), "--copies", "50",
                  "--json")
        assert out.returncode == 0, out.stderr
        summary = json.loads(out.stdout)
        from physics.player import load_player

        profile = load_player(str(out_json))
        assert profile.fit["shots"] == 30
        scales.append(summary["scale"])
    assert scales[0] < scales[1]
    out = run("calibrate", "--shots", str(good), "--out", str(tmp_path / "no" / "x.json"))
    assert out.returncode == 2 and "no such folder" in out.stderr


def test_the_league_wall_stands_wider_and_further_outside_the_post_than_shoulder_to_shoulder():
    from physics.setpiece import standard_wall

    ball = (22.0, 5.0)
    tight = standard_wall(ball, 7.32, players=5)
    loose = standard_wall(ball, 7.32, players=5, spacing_m=0.8, outside_post_m=0.8)
    assert tight.width_m == pytest.approx(2.5) and loose.width_m == pytest.approx(4 * 0.8 + 0.5)

    def outer_edge_outside_post(w) -> float:
        # The wall's face runs across the ball-to-post line; its outer end lies
        # beyond that line (signed distance, + away from the goal's middle).
        post = np.array([0.0, 3.66])
        u = (post - np.array(ball)) / np.linalg.norm(post - np.array(ball))
        t = np.array([-u[1], u[0]])
        c = np.array(w.center_xy)
        ends = [c + 0.5 * w.width_m * t, c - 0.5 * w.width_m * t]
        normal = t if t[1] > 0 else -t
        return max(float((e - np.array(ball)) @ normal) for e in ends)

    assert outer_edge_outside_post(tight) == pytest.approx(0.25, abs=1e-6)
    assert outer_edge_outside_post(loose) == pytest.approx(0.8, abs=1e-6)
