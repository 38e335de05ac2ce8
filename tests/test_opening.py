"""Issue 29, items 1, 2 and 5: the opening kick is on screen at once, with the league
taker's chance of scoring, before any kernel is ready; a record of another situation is
never drawn; the app caches what it solved for the next start; a Solve pressed while the
kernels get ready is queued; a port in TIME_WAIT can be served on at once."""

from __future__ import annotations

import json
import socket
import time

import numpy as np
import pytest
import viser

from app.gui import opening
from app.gui.main import build_app
from app.gui.worker import ROBUSTNESS_COPIES
from physics.flight import simulate
from physics.player import load_player
from physics.scenario import load

REGENERATE = "the shipped kick is stale: regenerate it with `python benchmarks/ship_kick.py`"


def taker():
    return load_player(opening.DEFAULT_TAKER)


def test_the_shipped_kick_is_the_default_scenarios():
    """Fails when assets/scenarios/default.json (or its ball, keeper or the taker)
    changed since benchmarks/ship_kick.py wrote the shipped kick."""
    s = load("default")
    record = opening.read(opening.shipped_path("default"), "shipped")
    assert record.key == opening.situation_key(s, taker()), REGENERATE
    assert opening.find(s, "default", taker(), environ={"FREEKICK_CACHE": "/nonexistent"}) \
        .source == "shipped"


def test_the_shipped_kick_still_flies_as_recorded():
    """Fails when the physics changed how the default kick flies or is judged, the
    scenario being the same: the app would replace it after its warm-up, but the
    first screen would show a kick that is not the model's for a few seconds."""
    from physics.chance import evaluate

    s = load("default")
    record = opening.read(opening.shipped_path("default"), "shipped")
    again = simulate(s, record.flight.kick)
    assert opening.same_flight(again, record.flight), REGENERATE
    assert np.allclose(again.positions_m, record.flight.positions_m, atol=1e-9)
    r = evaluate(s, record.flight.kick, taker().scatter, n=opening.COPIES, seed=opening.SEED)
    assert abs(r.p_goal - record.robustness.p_goal) < 1e-12, REGENERATE
    assert r.shares == pytest.approx(record.robustness.shares, abs=1e-12), REGENERATE


def test_the_default_scenario_given_by_its_path_opens_on_the_shipped_kick(tmp_path):
    from physics.files import SCENARIOS_DIR

    s = load(str(SCENARIOS_DIR / "default.json"))
    found = opening.find(s, str(SCENARIOS_DIR / "default.json"), taker(),
                         environ={"FREEKICK_CACHE": str(tmp_path)})
    assert found is not None and found.source == "shipped"


def test_the_key_follows_the_content_not_the_name():
    s = load("default")
    key = opening.situation_key(s, taker())
    assert opening.situation_key(s.replace(name="renamed"), taker()) == key
    assert opening.situation_key(s.replace(target_m=(0.0, -2.8, 2.0)), taker()) != key
    assert opening.situation_key(s, load_player("elite")) != key
    assert opening.situation_key(s, taker(), generations=50) != key
    assert opening.COPIES == ROBUSTNESS_COPIES  # the app's chance is the record's


def test_a_record_of_another_situation_is_never_drawn(tmp_path):
    env = {"FREEKICK_CACHE": str(tmp_path)}
    moved = load("default").replace(target_m=(0.0, 2.9, 2.0))
    # Under the default scenario's name, but another situation: the shipped kick is not
    # it, and nothing is cached yet.
    assert opening.find(moved, "default", taker(), environ=env) is None
    # A cached record under the right file name whose key is not the situation's
    # (edited by hand, or a hash collision of names) is not drawn either.
    shipped = opening.read(opening.shipped_path("default"), "shipped")
    key = opening.situation_key(moved, taker())
    opening.write(opening.cache_path(key, env), shipped)  # its key is the default's
    assert opening.find(moved, "default", taker(), environ=env) is None
    # A torn file is skipped, not an error.
    opening.cache_path(key, env).write_text('{"format": 1, "key": "')
    assert opening.find(moved, "default", taker(), environ=env) is None


def test_the_cache_round_trips_a_record(tmp_path):
    env = {"FREEKICK_CACHE": str(tmp_path)}
    moved = load("default").replace(target_m=(0.0, 2.9, 2.0))
    key = opening.situation_key(moved, taker())
    record = opening.solve_opening(moved, taker(), key, source="cache")
    path = opening.save_cache(record, env)
    assert path == opening.cache_path(key, env) and path.is_file()
    back = opening.find(moved, "somewhere/else.json", taker(), environ=env)
    assert back is not None and back.source == "cache"
    assert np.array_equal(back.flight.positions_m, record.flight.positions_m)
    assert back.flight.crossing() == record.flight.crossing()
    assert back.robustness.p_goal == record.robustness.p_goal
    assert np.allclose(back.robustness.crossings_m, record.robustness.crossings_m, atol=1e-4)
    json.loads(path.read_text())  # one JSON object


def test_the_first_screen_has_a_kick_its_card_and_the_chance_before_any_kernel():
    """build_app with the worker not started (no kernel has run in the app): the
    shipped kick is the best flight, the card says it in km/h with P(goal) for the
    league taker, named, and against whom; Solve is there."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, "default", start=False)
        assert not app.worker.ready.is_set()
        shipped = opening.read(opening.shipped_path("default"), "shipped")
        assert app.state.best is not None and app.state.display is app.state.best
        assert np.array_equal(app.state.best.positions_m, shipped.flight.positions_m)
        card = app.panels.result.content
        assert card.startswith("### GOAL") and "km/h" in card and "**Strike**" in card
        assert "P(goal)" in card and "league taker (no player picked)" in card
        assert "against a league keeper and the wall" in card
        assert "league taker" in app.panels.robustness.content
        assert app.view.label.visible and "P(goal)" in app.view.label.text
        assert app.panels.solve_button.label == "Solve" and not app.panels.solve_button.disabled
        assert len(app.scene.best_line.points) > 10  # the flight is drawn
        assert app.state.robustness.p_goal == shipped.robustness.p_goal
        # The exports name whose chance it is (the default taker's).
        report = app.coaching.kick_report()
        assert report["player"]["name"] == "league" and "robustness" in report
        assert any("P(goal)" in line and "for league" in line
                   for line in app.coaching.caption())
    finally:
        server.stop()


def test_a_changed_scenario_opens_on_a_solve_not_the_stale_kick(tmp_path, monkeypatch):
    """A scenario file that is no longer the shipped kick's: nothing is drawn at first
    (the card asks for a solve), the app solves it, and caches it for the next start,
    which opens on the cached kick."""
    monkeypatch.setenv("FREEKICK_CACHE", str(tmp_path / "cache"))
    data = load("default").to_json()
    data["target"] = [0.0, 2.9, 2.0]  # the other top corner
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(data))
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, str(path), start=False)
        assert app.state.best is None and "km/h" not in app.panels.result.content
        app.stop()
    finally:
        server.stop()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, str(path))  # waits for the kernels and the opening solve
        assert app.state.best is not None and "P(goal)" in app.panels.result.content
        cached = list((tmp_path / "cache").glob("opening-*.json"))
        assert len(cached) == 1
        solved = app.state.best
        app.stop()
    finally:
        server.stop()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, str(path), start=False)
        assert app.worker.opening is not None and app.worker.opening.source == "cache"
        assert np.array_equal(app.state.best.positions_m, solved.positions_m)
        assert "km/h" in app.panels.result.content
    finally:
        server.stop()


def test_solve_pressed_while_the_kernels_get_ready_is_queued_and_said():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, "default", start=False)
        app.panels.solve_button.value = True  # a click (event.client is None)
        assert app.state.solving  # queued, not refused
        assert "Solve is queued" in app.panels.status.content
        assert "Getting the solver ready" in app.panels.status.content
        app.worker.start()
        app.animator.start()
        t0 = time.monotonic()
        while app.state.solving and time.monotonic() - t0 < 120:
            time.sleep(0.05)
        assert not app.state.solving and app.worker.last_result is not None
        assert app.panels.status.content.startswith("Done")
        app.stop()
    finally:
        server.stop()


def test_the_opening_kick_is_flown_again_once_the_kernels_are_ready():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        app = build_app(server, "default")
        t0 = time.monotonic()
        while app.animator.frames == 0 and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        assert app.animator.frames > 0  # the ball plays once the kernels are ready
        assert app.worker.last_result is None  # no solve: the drawn kick is the model's
        assert app.panels.status.content == "Ready."
        assert "P(goal)" in app.panels.result.content
        app.stop()
    finally:
        server.stop()


def test_a_port_in_time_wait_can_be_served_at_once_and_a_listened_one_cannot():
    """The side that closes first keeps TIME_WAIT: a server stopped with a browser
    still connected. A plain bind (the old check) is refused; the check now passes,
    and a port something listens on is still reported."""
    from app.cli.serve import PortTakenError, check_port

    listener = socket.socket()
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    port = listener.getsockname()[1]
    client = socket.create_connection(("127.0.0.1", port))
    conn, _ = listener.accept()
    with pytest.raises(PortTakenError, match=f"port {port}"):
        check_port("127.0.0.1", port)  # listening: taken
    listener.close()
    conn.close()  # the server's side closes first: it is the one in TIME_WAIT
    time.sleep(0.2)
    client.close()
    plain = socket.socket()
    try:
        with pytest.raises(OSError):
            plain.bind(("127.0.0.1", port))  # what the old check did, refused
    finally:
        plain.close()
    check_port("127.0.0.1", port)  # no error
