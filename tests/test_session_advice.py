"""Issue 29, item 6: a session is compared with the optimum of the player's own kind
of kick (a solve around his mean kick, against the same wall and keeper), not with one
global optimum of another kind; the global one is said beside it when it scores more
by a margin; a goal is called a goal, and the distance from the target is named so."""

from __future__ import annotations

import statistics
import subprocess
import sys
from pathlib import Path

from physics.coaching.session import his_kind_bounds, mean_kick, read_csv
from physics.kick import to_launch_terms
from physics.scenario import load
from physics.solvers import solve

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "assets" / "sessions" / "example.csv"


def corrections(s, kicks, optimum):
    """Per kick: |aim change| and |spin-axis change| in degrees, towards `optimum`."""
    t = to_launch_terms(optimum, s.ball_position_m, s.target_m)
    aim = [abs(t.azimuth_deg - k.terms.azimuth_deg) for k in kicks]
    axis = [abs((t.axis_tilt_deg - k.terms.axis_tilt_deg + 180) % 360 - 180) for k in kicks]
    return aim, axis


def test_the_example_session_is_told_small_changes_towards_his_kind_of_kick():
    s = load("four-man")  # the wall the example session was kicked against
    kicks = read_csv(EXAMPLE.read_text()).kicks
    his = solve(s, "default", seed=0, report_copies=10,
                bounds=his_kind_bounds(mean_kick(s, kicks), s.search.bounds()))
    assert his.scored  # his kind of kick can score from here
    aim, axis = corrections(s, kicks, his.kick)
    assert statistics.median(aim) <= 5.0 and statistics.median(axis) <= 45.0, (aim, axis)
    # The global optimum is another kind of kick: the old advice turned every axis far.
    best = solve(s, "default", seed=0, report_copies=10)
    _, far = corrections(s, kicks, best.kick)
    assert statistics.median(far) > 45.0


def test_the_box_stays_inside_his_ranges():
    s = load("four-man")  # the wall the example session was kicked against
    kicks = read_csv(EXAMPLE.read_text()).kicks
    base = s.search.bounds()
    b = his_kind_bounds(mean_kick(s, kicks), base)
    assert (b[:, 0] >= base[:, 0] - 1e-12).all() and (b[:, 1] <= base[:, 1] + 1e-12).all()
    assert (b[:, 1] > b[:, 0]).all()
    g = mean_kick(s, kicks).genes()
    # His mean kick is in its own box wherever it is inside his ranges (the direction's
    # n3 of a 22 deg launch, 0.38, is above the default scenario's 0.35 before
    # normalising: there the box is the range's edge).
    in_range = (g >= base[:, 0]) & (g <= base[:, 1])
    inside = (g >= b[:, 0] - 1e-12) & (g <= b[:, 1] + 1e-12)
    assert in_range.sum() >= 6 and inside[in_range].all()


def test_the_session_command_says_goal_distance_and_both_optima():
    out = subprocess.run([sys.executable, "-m", "app.cli", "session", str(EXAMPLE),
                          "--scenario", "four-man"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    rows = [line for line in out.stdout.splitlines() if line.startswith("kick ")]
    assert len(rows) == 12
    goals = [r for r in rows if " GOAL " in r]
    # 7 of the 12 score against the four-man wall and the issue-28 keeper (9 before it).
    assert len(goals) == 7 and all("cm from the target; to his optimum:" in r for r in rows)
    assert " miss " not in out.stdout
    assert "his optimum  dipper" in out.stdout  # his kind: topspin-heavy, as his kicks
    also = [line for line in out.stdout.splitlines() if line.startswith("also ")]
    assert len(also) == 1 and "curler" in also[0] and "scores more from here" in also[0]


def test_the_apps_measured_kicks_are_corrected_towards_his_kind_of_kick():
    import time

    import viser

    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        # The wall the example session was kicked against (the old four-man default).
        app = build_app(server, "four-man")  # opens on the solved kick (a sidespin curler)
        app.coaching.import_csv("example.csv", EXAMPLE.read_bytes())
        t0 = time.monotonic()
        while len(app.state.flown) < 12 and time.monotonic() - t0 < 120:
            time.sleep(0.1)
        note = app.coaching.c.note.content
        assert "**12 measured kicks, 7 goals**" in note  # 9 before the issue-28 keeper
        assert "**goal**, " in note and "cm from the target. To his optimum" in note
        assert "scores more from here" in note and "for the best kick of his own kind" in note
        s = app.state.scenario
        kicks = [f.kick for f in app.state.flown]
        his = app.worker._his_optimum[3]
        aim, axis = corrections(s, kicks, his)
        assert statistics.median(aim) <= 5.0 and statistics.median(axis) <= 45.0
        app.stop()
    finally:
        server.stop()
