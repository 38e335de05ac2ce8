"""The result card's words (app/gui/card.py), without a browser or a server:
real flights of the default scenario, and flights moved to cross the goal line
where a test needs them."""

import csv
import dataclasses
import io
import re
from types import SimpleNamespace

import numpy as np
import pytest

from app.gui import card as rc
from physics.coaching.export import captioned_png, kick_csv, kick_report
from physics.flight import simulate
from physics.kick import LaunchTerms, from_launch_terms
from physics.scenario import load
from physics.solvers import solve


@pytest.fixture(scope="module")
def s():
    return load("four-man")


@pytest.fixture(scope="module")
def solved(s):
    return solve(s, "default", seed=0).flight


def fly(s, kmh, launch, aim, rpm, tilt):
    return simulate(s, from_launch_terms(LaunchTerms(kmh / 3.6, launch, aim, rpm, tilt),
                                         s.ball_position_m, s.target_m))


def crossing_at(flight, y, z, outcome):
    """The flight moved so that it crosses the goal line at (y, z), with an outcome."""
    p = flight.positions_m.copy()
    i = int(np.nonzero(p[:, 0] <= 0)[0][0]) if np.any(p[:, 0] <= 0) else len(p) - 1
    a = np.array([0.5, y, z])
    b = np.array([-0.5, y, z])
    p[: i] = a
    p[i:] = b
    return dataclasses.replace(flight, positions_m=p, outcome=outcome)


def test_the_solved_kick_reads_as_a_coach_says_it(s, solved):
    c = rc.card(s, solved)
    # The default target is the top-left corner (y -2.9, z 2.0 of a 7.32 x 2.44 goal).
    assert c.title == "GOAL, top-left corner"
    speed, kind, strike = c.lines
    assert re.fullmatch(r"\*\*\d+ km/h\*\*, launched at \*\*\d+°\*\*, \d+\.\d° (left|right) "
                        r"of the target", speed)
    assert kind.split("**")[1].split(",")[0].lower() in ("curler", "dipping curler", "dipper",
                                                         "knuckle", "driven")
    assert strike.startswith("**Strike**: ") and " cm " in strike
    md = rc.card_markdown(c)
    # No signs with a legend, no physics: words only.
    assert "+" not in md and not re.search(r"(?<![\w])-\d", md)
    for word in ("cost", "Pi", "rifle", "tilt", "frame", "copies"):
        assert word not in md


def test_where_in_the_goal(s):
    h, w = s.goal_height_m, s.goal_width_m
    assert rc.where_in_goal(s, -3.0, 2.2) == "top-left corner"
    assert rc.where_in_goal(s, 3.0, 0.2) == "bottom-right corner"
    assert rc.where_in_goal(s, 3.0, 1.2) == "right side, mid-height"
    assert rc.where_in_goal(s, 0.0, h - 0.1) == "under the bar, centre"
    assert rc.where_in_goal(s, 0.2, 0.2) == "low, through the middle"
    assert rc.where_in_goal(s, w / 6 - 0.01, h / 2) == "straight down the middle"


def test_misses_say_by_how_much_and_which_side(s, solved):
    r = s.ball_radius_m
    over = crossing_at(solved, -1.0, s.goal_height_m + r + 0.20, "ground")
    assert rc.outcome_words(s, over) == "over the bar by 20 cm"
    wide = crossing_at(solved, s.goal_width_m / 2 + r + 1.3, 1.0, "ground")
    assert rc.outcome_words(s, wide) == "wide of the right post by 1.3 m"
    post = crossing_at(solved, -(s.goal_width_m / 2), 1.0, "net")
    assert rc.outcome_words(s, post) == "hits the left post"
    bar = crossing_at(solved, 0.5, s.goal_height_m, "net")
    assert rc.outcome_words(s, bar) == "hits the crossbar"
    saved = crossing_at(solved, 3.0, 0.3, "saved")
    assert rc.outcome_words(s, saved) == "SAVED by the keeper (bottom-right corner)"
    # Real flights: into the wall, and one that falls short of the line: with the
    # paper's model it ends there; with the measured one it bounces on, here wide.
    assert rc.outcome_words(s, fly(s, 97, 14, 0, 550, -90)) == "blocked by the wall"
    paper = s.replace(aero="paper")
    short = fly(paper, 97, 2, 0, 550, 90)
    assert short.outcome == "ground" and rc.outcome_words(paper, short).startswith(
        "short: lands ")
    on = fly(s, 97, 2, 0, 550, 90)
    assert on.bounce is not None and rc.outcome_words(s, on).startswith("wide of the")


def test_the_kind_of_kick_and_the_foot(s):
    assert rc.kind_of_kick(80, 90) == ("knuckle", "")
    assert rc.kind_of_kick(600, 90) == ("curler", "curls left")
    assert rc.kind_of_kick(600, -80) == ("curler", "curls right")
    assert rc.kind_of_kick(600, 180) == ("dipper", "")
    assert rc.kind_of_kick(600, 10) == ("driven", "")
    assert rc.kind_of_kick(600, 130) == ("dipping curler", "curls left")
    assert rc.surface_for("curler", "curls left").startswith("inside of the right foot")
    assert rc.surface_for("curler", "curls right").startswith("inside of the left foot")
    assert rc.surface_for("knuckle", "") == "laces"
    assert rc.contact_words(0.0, 0.015) == "1.5 cm above centre"
    assert rc.contact_words(-0.02, -0.011) == "1.1 cm below centre, 2.0 cm right of centre"
    assert rc.aim_words(2.04) == "2.0° left of the target"
    assert rc.aim_words(-3.0) == "3.0° right of the target"
    # A knuckle ball, flown: the card says so, struck with the laces.
    c = rc.card(s, fly(s, 110, 13, 1, 60, 0))
    assert c.lines[1].startswith("**Knuckle**") and "laces" in c.lines[2]


def robustness(p, **shares):
    base = {"goal": p, "wall": 0, "over": 0, "wide": 0, "frame": 0, "short": 0, "saved": 0}
    base.update(shares)
    return SimpleNamespace(p_goal=p, shares=base)


def test_p_goal_and_why_the_forgiving_kick_aims_away(s, solved):
    player = SimpleNamespace(name="academy <b>")
    c = rc.card(s, solved, robustness=robustness(0.45, saved=0.3, over=0.2, wide=0.05),
                player=player)
    from physics.realism.league import league_probs

    ref = round(100 * float(league_probs(22.0, 0.0)[0, 0]))
    assert c.chance == ("**P(goal) 45 %** for academy &lt;b&gt; (misses: saved 30 %, over "
                        "20 %, wide 5 %), against a league keeper and the wall; a league "
                        f"taker scores {ref} % from here.")
    # Without a keeper or a wall, the card says so.
    bare = rc.card(s.replace(keeper=None, wall=None), solved,
                   robustness=robustness(0.45), player=player)
    assert "against an empty goal, no wall;" in bare.chance
    # The forgiving kick crosses the line away from the spot (-2.9, 2.0): 1.9 m to the
    # middle and 1.4 m lower.
    moved = crossing_at(solved, -1.0, 0.6, "goal")
    c = rc.card(s, moved, robustness=robustness(0.76), needle=robustness(0.45),
                player=player, objective="forgiving")
    assert c.why == ("aims 2.4 m from your spot (1.9 m right, 1.4 m lower): scores 76 % "
                     "against 45 % for the kick that hits the spot exactly")
    md = rc.card_markdown(c, source="Most forgiving kick")
    assert md.startswith("### Most forgiving kick: GOAL, low, through the middle")
    assert "- Why here: aims 2.4 m" in md and "P(goal) 76 %" in md


def test_a_stale_result_is_never_shown_as_current(s, solved):
    c = rc.card(s, solved, robustness=robustness(0.5), player=SimpleNamespace(name="x"))
    previous = rc.card_markdown(c, "previous")
    assert previous.startswith("*Solving: the last result, greyed, is not for this solve.*")
    assert 'opacity:0.45' in previous
    streaming = rc.card_markdown(c, "best so far")
    assert streaming.startswith("### Best so far: GOAL")
    assert "not the answer yet" in streaming and "P(goal)" not in streaming  # not for it
    assert rc.card_label(c, "best so far").startswith("Best so far: GOAL")
    assert rc.card_label(c, "previous").startswith("(last result)")
    assert rc.idle_markdown(True) == rc.SOLVING and rc.idle_markdown(False) == rc.PRESS_SOLVE
    # The scene's label is plain text: no markdown.
    assert "**" not in rc.card_label(c) and "P(goal) 50 %" in rc.card_label(c)


def test_the_what_if_kick_uses_the_cards_words(s):
    over = fly(s, 110, 22, 9, 600, -90)
    text = rc.whatif_markdown(s, over)
    assert text.startswith(f"**What-if: {rc.outcome_words(s, over)}**")
    assert "km/h" in text and "**Strike**" in text


def test_the_picture_caption_and_the_kick_csv(s, solved):
    player = SimpleNamespace(name="academy")
    lines = rc.caption_lines(s, solved, robustness(0.45), player)
    assert lines[0] == ("Situation: 22.0 m out, central; wall of 4 at 9.15 m, 1.85 m tall; "
                        "league keeper")
    assert lines[1] == "Kick: GOAL, top-left corner" and lines[-1].startswith("P(goal) 45 %")
    from PIL import Image

    png = captioned_png(np.full((72, 128, 3), 90, np.uint8), lines)
    img = Image.open(io.BytesIO(png))
    assert img.size[0] == 128 and img.size[1] > 72
    assert img.info["Description"] == "\n".join(lines)
    pixels = np.asarray(img.convert("L"))
    assert (pixels[80:] < 128).any()  # the caption's ink, below the picture
    # The kick CSV rounds as a launch monitor reports: 0.1 km/h, 0.1 degree, whole rpm.
    row = next(csv.DictReader(io.StringIO(kick_csv(kick_report(s, solved)))))
    assert re.fullmatch(r"\d+\.\d", row["speed_kmh"]) and re.fullmatch(r"\d+", row["spin_rpm"])
    assert re.fullmatch(r"-?\d+\.\d", row["launch_deg"]) and "speed_mps" in row


def test_a_sessions_average_in_a_coachs_units():
    stats = {"speed_mps": {"mean": 25.0, "sd": 1.1}, "launch_deg": {"mean": 15.2, "sd": 2.0},
             "azimuth_deg": {"mean": -1.2, "sd": 1.0}, "spin_rpm": {"mean": 480.0, "sd": 60.0},
             "tilt_deg": {"mean": 85.0, "sd": 9.0}}
    assert rc.session_words(stats) == ("speed 90 km/h (give or take 4), launch 15° (2.0), "
                                       "aim 1.2° right (1.0°), spin 480 rpm (60); the average "
                                       "kick a curler")


def test_corrections_say_faster_or_slower():
    assert rc.correction_words("+1.2 m/s (+4 km/h), aim 1.0 deg further left") == (
        "4 km/h faster, aim 1.0 deg further left")
    assert rc.correction_words("-0.1 m/s (-0 km/h)") == "0.1 m/s slower"
    assert rc.correction_words("nothing: this is the kick") == "nothing: this is the kick"


def test_the_signed_sliders_are_said_in_words():
    """Target & wall's note: the target and the wall left or right, never a sign."""
    from app.gui.card import aim_point_words
    from physics.scenario import load

    s = load("four-man")  # target y = -2.9 (the kicker's left), wall centre y = -0.42
    words = aim_point_words(s)
    assert "2.90 m left of the middle, 2.00 m up" in words and "(top-left corner)" in words
    assert "the wall 0.42 m to the left of the line to goal" in words
    mirrored = s.replace(target_m=(0.0, 2.9, 2.0),
                         wall=dataclasses.replace(s.wall, center_xy=(12.86, 0.42)))
    words = aim_point_words(mirrored)
    assert "2.90 m right of the middle" in words and "0.42 m to the right" in words
    assert "-" not in words.replace("top-right", "")
