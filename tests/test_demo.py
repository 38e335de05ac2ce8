"""The live demo (app/gui/demo.py): the famous free kicks rebuilt within their published
figures, and the demo cycling in the app (famous kick, live solve), stopped again."""

import time

import pytest
import viser

from app.gui import card as rc
from app.gui.demo import FAMOUS, KNUCKLE_MAX_RPM, famous_note, programme, reconstruct
from app.gui.main import build_app
from physics.kick import to_launch_terms
from physics.scenario import load


@pytest.mark.parametrize("fk", FAMOUS, ids=lambda fk: fk.title.split(" v ")[0])
def test_a_famous_kick_is_rebuilt_within_its_published_figures(fk):
    s, result = reconstruct(load("default"), fk)
    assert result.outcome == "goal", rc.outcome_words(s, result.flight)
    bx, by, _ = s.ball_position_m
    assert (bx, by) == fk.ball_xy_m and s.target_m == fk.target_m
    assert s.wall is not None and s.wall.players == fk.wall_players
    t = to_launch_terms(result.flight.kick, s.ball_position_m, s.target_m)
    if fk.speed_kmh is not None:
        assert t.speed_kmh == pytest.approx(fk.speed_kmh, rel=0.011)
    if fk.curl == "knuckle":
        assert t.spin_rpm <= KNUCKLE_MAX_RPM + 1e-6
    elif fk.spin_rpm is not None:
        assert t.spin_rpm == pytest.approx(fk.spin_rpm, rel=0.11)
    card = rc.card(s, result.flight)
    if fk.curl in ("left", "right"):
        assert f"curls {fk.curl}" in card.lines[1]  # the way it went, in the card's words
    else:
        assert card.lines[1].startswith("**Knuckle**")
    note = famous_note(fk)
    assert "Published: " in note and "Estimated here: " in note


def test_the_programme_alternates_famous_kicks_and_live_solves():
    items = programme()
    assert [i.kind for i in items] == ["famous", "live"] * len(FAMOUS)
    assert [i.famous.title for i in items if i.kind == "famous"] == [f.title for f in FAMOUS]


def test_the_demo_runs_in_the_app_and_stops(monkeypatch):
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    cards: list[str] = []
    app.view.card_listeners.append(cards.append)
    saved = []
    app.worker.solved_listeners.append(lambda: saved.append(1))  # the squad's recorder
    try:
        demo = app.controls.demo
        demo.hold_s = 0.3
        before = app.state.scenario
        app.controls.on_demo(None)  # the Demo button
        assert app.controls.demo_button.label == "Stop demo"
        assert app.state.slow_motion == 0.5  # replays in slow motion
        t0 = time.perf_counter()
        while len(demo.played) < 3 and time.perf_counter() - t0 < 90:
            time.sleep(0.05)
        assert demo.played[:2] == [FAMOUS[0].title, "live solve from 20 m"], demo.played
        assert any(c.startswith(f"### {FAMOUS[0].title} (reconstructed): GOAL") for c in cards)
        assert any(c.startswith("### Best so far: ") for c in cards)  # the live solve streams
        assert "Demo: " in app.controls.demo_note.content
        assert not saved  # the demo's solves are not a coaching session's
        app.controls.on_demo(None)  # pressed again: stops
        assert not demo.running and app.controls.demo_button.label == "Demo"
        assert app.state.slow_motion == 1.0
        t0 = time.perf_counter()  # the coach's situation comes back
        while (app.state.scenario != before or "back to your situation" not in
               app.controls.demo_note.content) and time.perf_counter() - t0 < 30:
            time.sleep(0.05)
        assert app.state.scenario == before
        assert "back to your situation" in app.controls.demo_note.content
    finally:
        app.controls.demo.stop()
        app.stop()
        server.stop()


def test_freekick_demo_is_a_command():
    from app.cli import build_parser

    args = build_parser().parse_args(["demo", "--port", "8099"])
    assert args.command == "demo" and args.port == 8099
