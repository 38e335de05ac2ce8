"""Honest inputs, the stale-result rule, solve on release and the size of what each
screen is sent, on the real app in-process with raw websocket clients (what a
browser sends, byte for byte)."""

import threading
import time

import msgspec
import numpy as np
import pytest
import viser
from viser import _messages
from viser_clients import wait_for
from websockets.sync.client import connect

from app.gui import card as rc
from app.gui.main import build_app
from app.gui.view import DRAWN_POINTS, MAX_DRAWN_KICKS
from physics.coaching.session import MAX_ROWS

HEADER = "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg"


class Screen:
    """A raw client: reports a camera (so viser counts it), sends GUI values as the
    browser does, and counts the bytes it is sent."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                          max_size=None)
        self.bytes = 0
        self.last = time.perf_counter()
        self.stop = threading.Event()
        self.send(_messages.ViewerCameraMessage((1, 0, 0, 0), (30, 0, 3), 1.0, 0.01, 1000.0,
                                                480, 640, (0, 0, 1), (0, 0, 1)))
        threading.Thread(target=self.drain, daemon=True).start()

    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set(self, handle, value) -> None:
        self.send(_messages.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def drain(self) -> None:
        while not self.stop.is_set():
            try:
                self.bytes += len(self.ws.recv(timeout=0.2))
                self.last = time.perf_counter()
            except TimeoutError:
                continue
            except Exception:
                return

    def close(self) -> None:
        self.stop.set()
        self.ws.close()


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    yield a
    a.stop()
    server.stop()


@pytest.fixture(scope="module")
def screen(app):
    before = set(app.server.get_clients())
    s = Screen(app.server.get_port())
    wait_for(lambda: set(app.server.get_clients()) - before, what="the screen")
    yield s
    s.close()


def idle(app):
    wait_for(lambda: not app.state.solving and not app.view.pending, what="an idle worker")


def test_typed_numbers_are_read_on_the_server_and_put_back(app, screen):
    c = app.controls.c
    idle(app)
    gens = app.state.generations
    # viser's number box would have sent 19 for "1e9"; the text field sends what was typed.
    screen.set(c.generations, "1e9")
    wait_for(lambda: c.generations.note.visible, what="the note")
    assert c.generations.note.content == (
        "**Generations**: 1,000,000,000 is above the most (at most 100,000); using "
        f"{gens}.")
    assert app.state.generations == gens
    wait_for(lambda: c.generations.text.value == str(gens), timeout=5, what="the value put back")
    screen.set(c.seed, "abc")
    wait_for(lambda: "not a number" in c.seed.note.content, what="abc's note")
    assert c.seed.note.content == "**Seed**: 'abc' is not a number; using 0."
    wait_for(lambda: c.seed.text.value == "0", timeout=5, what="the field back")
    # Still typing ("1e" on the way to "1e3"): nothing is put back under the fingers.
    screen.set(c.generations, "1e")
    # viser's pool may run two updates out of order: send 1e3 once 1e has arrived.
    wait_for(lambda: c.generations.text.value == "1e", timeout=5, what="1e on the server")
    time.sleep(0.3)
    screen.set(c.generations, "1e3")
    wait_for(lambda: app.state.generations == 1000, what="1e3 accepted")
    assert not c.generations.note.visible
    time.sleep(c.generations.REWRITE_AFTER_S + 0.3)
    assert c.generations.text.value == "1e3"  # a good value stays as typed
    c.generations.value = 12.5  # from Python too: refused, not cut to 12
    assert app.state.generations == 1000 and "takes a whole number" in c.generations.note.content
    c.generations.value = gens


def test_a_slider_value_out_of_range_says_the_limit_below_it(app, screen):
    c = app.controls.c
    idle(app)
    layout_before = app.state.wall_layout.distance_m
    screen.set(c.wall_distance, 1.0)
    note = app.controls.notes[c.wall_distance._impl.uuid].note
    wait_for(lambda: note.visible, what="the wall's note")
    # The default's wall (the league set piece) stands 9.54 m from the ball.
    assert note.content == "**Wall distance**: 1 m is below the least, 3 m; using 9.55 m."
    assert app.state.wall_layout.distance_m == layout_before
    assert c.wall_distance.value == pytest.approx(9.55)  # shown as used
    screen.set(c.wall_height, 13.0)  # "1e3" as the number box sends it
    hnote = app.controls.notes[c.wall_height._impl.uuid].note
    wait_for(lambda: hnote.visible)
    assert hnote.content == "**Wall height**: 13 m is above the most, 2.6 m; using 1.85 m."
    # A good value takes the note away.
    screen.set(c.wall_height, 1.85)
    wait_for(lambda: not hnote.visible, what="the note to go")


def test_measured_kicks_beyond_a_human_or_the_player_are_refused(app, screen):
    k = app.coaching.c
    idle(app)
    told = []
    original = app.coaching.notify_client
    app.coaching.notify_client = lambda client, title, body: told.append((title, body))
    try:
        screen.set(k.speed, "500")
        wait_for(lambda: k.speed.problem is not None, what="500 km/h refused")
        assert k.speed.note.content == ("**Ball speed**: 500 km/h is faster than any human "
                                        "kick (at most 200 km/h); using 95 km/h.")
        k.add.value = True  # Add now would add 95 km/h, not what the screen shows
        assert told[-1] == ("Not added", k.speed.problem.replace("**", ""))
        assert not app.state.measured
        k.launch.value = -90
        assert k.launch.note.content.startswith("**Launch**: -90° would go into the ground "
                                                "(at least -10°)")
        wait_for(lambda: k.speed.problem is None and k.launch.problem is None, timeout=5)
        assert k.speed.text.value == "95" and k.launch.text.value == "15"
        # Within a human's range but beyond the picked player's.
        app.controls.c.player.value = "academy"
        wait_for(lambda: app.state.player is not None)
        k.speed.value = 130.0
        k.add.value = True
        assert told[-1][0] == "Not added" and told[-1][1].startswith(
            "130 km/h is faster than academy kicks (at most 101 km/h)")
        assert not app.state.measured
    finally:
        k.speed.value = 95.0
        app.controls.c.player.value = "none (the scenario's ranges)"
        app.coaching.notify_client = original


def test_the_card_greys_out_streams_and_never_says_press_solve_mid_solve(app):
    c = app.controls.c
    idle(app)
    seen: list[tuple[bool, str]] = []
    app.view.card_listeners.append(lambda text: seen.append((app.state.solving, text)))
    try:
        assert app.worker.request_solve()
        wait_for(lambda: not app.state.solving, what="a first solve")
        c.method.value = "paper"
        c.generations.value = 3000
        seen.clear()
        assert app.worker.request_solve()
        wait_for(lambda: any(t.startswith("### Best so far") for _, t in seen),
                 what="the streamed card")
        assert not app.panels.picture.visible  # the old kick's strike point is not shown
        c.target_y.value = 1.5  # a slider moved mid-solve
        wait_for(lambda: app.state.solving and app.state.best is None, what="the re-solve")
        app.worker.request_cancel()
        idle(app)
    finally:
        app.view.card_listeners.clear()
        c.method.value = "default"
        c.generations.value = 500
        c.target_y.value = -2.9
        idle(app)
    texts = [t for _, t in seen]
    assert texts[0].startswith("*Solving: the last result, greyed")  # the old one, greyed
    assert any(t.startswith("### Best so far: ") for t in texts)
    assert rc.SOLVING in texts  # the moved situation, while it is solved again
    assert rc.PRESS_SOLVE not in texts  # never while a solve runs (it ran all along)


def test_moving_the_target_solves_on_release_with_the_old_flight_ghosted(app):
    c = app.controls.c
    idle(app)
    assert app.worker.request_solve()
    idle(app)
    old = app.state.best
    resolves = app.worker.resolves
    seen: list[str] = []
    app.view.card_listeners.append(seen.append)
    # A drag: a burst of updates, one solve after the last.
    for y in np.linspace(-2.9, 2.0, 15):
        c.target_y.value = round(float(y), 2)
        time.sleep(0.01)
    released = time.perf_counter()
    assert app.view.ghost.visible and app.view.ghost_flight is old  # ghosted meanwhile
    wait_for(lambda: app.state.best is not None and not app.state.solving, what="the solve")
    latency = time.perf_counter() - released
    app.view.card_listeners.remove(seen.append)
    assert app.worker.resolves == resolves + 1  # the burst was one solve
    assert rc.PRESS_SOLVE not in seen and rc.SOLVING in seen  # a solve is on its way
    assert app.state.scenario.target_m[1] == 2.0
    assert np.linalg.norm(app.state.best.end_m[1:] - np.array([2.0, 2.0])) < 0.3
    assert not app.view.ghost.visible
    # How soon is measured in benchmarks/streaming.py ("release to result"), not here:
    # a loaded CI machine took 2.7 s where an idle one takes under 1 s.
    print(f"solve on release: {latency:.2f} s from the last update to the result")
    c.target_y.value = -2.9
    idle(app)


def test_a_new_keeper_air_or_ball_solves_on_release_too(app):
    """Not only the target, wall and ball's place: whatever changes the kick that beats
    the situation (the keeper, the air, the ball type) solves it again."""
    idle(app)
    k, a = app.keeper.c, app.air.c
    for change, undo, what in (
            (lambda: setattr(k.profile, "value", "youth"),
             lambda: setattr(k.profile, "value", "elite"), "the keeper"),
            (lambda: setattr(a.altitude, "value", 2240.0),
             lambda: setattr(a.altitude, "value", 0.0), "the air"),
            (lambda: setattr(a.ball, "value", "jabulani"),
             lambda: setattr(a.ball, "value", "match-modern"), "the ball")):
        resolves, version = app.worker.resolves, app.state.version
        change()
        assert app.state.version > version, what
        wait_for(lambda n=resolves + 1: app.worker.resolves == n and not app.state.solving
                 and not app.view.pending, what=f"a solve for {what}")
        assert app.state.best is not None and app.state.best.outcome in ("goal", "saved")
        undo()
        idle(app)


def test_what_if_starts_from_the_solved_kick_and_says_its_outcome(app):
    c = app.controls.c
    idle(app)
    assert app.worker.request_solve()
    idle(app)
    best = app.state.best
    c.whatif_on.value = True
    wait_for(lambda: app.controls.c.whatif_note.content.startswith("**What-if: "))
    from physics.kick import to_launch_terms

    s = app.state.scenario
    t = to_launch_terms(best.kick, s.ball_position_m, s.target_m)
    assert c.speed.value == pytest.approx(t.speed_kmh, abs=0.26)
    assert c.spin.value == pytest.approx(t.spin_rpm, abs=5.1)
    # The sliders show the kick on their steps, but the first flight is the solved kick
    # itself: a needle kick rounded to the sliders can be saved (CI, seed 0, 2026-12).
    assert app.state.manual == t
    assert c.whatif_note.content.startswith("**What-if: GOAL")
    c.launch.value = 30.0  # far too high: it says so, live
    wait_for(lambda: "over the bar by" in c.whatif_note.content or "wide" in
             c.whatif_note.content, what="the miss in words")
    c.whatif_on.value = False
    caption = app.coaching.caption()
    assert caption[0].startswith("Situation: 22.0 m out") and caption[1].startswith("Kick: ")


def test_a_20000_row_session_is_refused_at_once_and_screens_stay_small(app, screen):
    idle(app)
    told = []
    original = app.coaching.notify_client
    app.coaching.notify_client = lambda client, title, body: told.append((title, body))
    other = Screen(app.server.get_port())
    try:
        wait_for(lambda: len(app.server.get_clients()) >= 2)
        time.sleep(1.0)
        start = (screen.bytes, other.bytes)
        rows = "\n".join(f"k{i},{20 + i % 10},{12 + i % 7},{-3 + i % 5},{400 + i % 300},"
                         f"{80 + i % 40}" for i in range(20_000))
        content = (HEADER + "\n" + rows + "\n").encode()
        assert len(content) < 1_000_000  # under the upload's byte limit: the rows count
        t0 = time.perf_counter()
        app.coaching.import_csv("big.csv", content)
        assert time.perf_counter() - t0 < 1.0
        assert told[-1] == ("Cannot import", "big.csv has 20,000 kicks; one session in the app "
                            "holds at most 1,000. Split the file (one session per file) and "
                            "import it in parts.")
        assert not app.state.measured
        assert "Not imported" in app.coaching.c.note.content
        # The file's name is the screen's to choose: it is shown, never run (viser's
        # markdown renders raw HTML).
        app.coaching.import_csv("<img src=x onerror=alert(1)>.csv", content)
        assert "<img" not in app.coaching.c.note.content
        assert "&lt;img src=x onerror=alert(1)&gt;.csv has 20,000" in app.coaching.c.note.content
        # A full session (1,000 kicks) is flown; 250 are drawn, thinned, for each screen.
        full = (HEADER + "\n" + "\n".join(rows.splitlines()[:MAX_ROWS]) + "\n").encode()
        app.coaching.import_csv("full.csv", full)
        wait_for(lambda: len(app.state.flown) == MAX_ROWS, timeout=120, what="1000 flown")
        wait_for(lambda: "the last 250 are drawn" in app.coaching.c.note.content)
        time.sleep(1.0)
        sent = [screen.bytes - start[0], other.bytes - start[1]]
        pts = app.scene.session_lines.points
        assert len(pts) <= MAX_DRAWN_KICKS * (DRAWN_POINTS - 1)
        # Responsive: a value from one screen reaches the app at once.
        t0 = time.perf_counter()
        other.set(app.controls.c.seed, "7")
        wait_for(lambda: app.state.seed == 7, timeout=5, what="a screen's value")
        answer = time.perf_counter() - t0
        print(f"bytes sent per screen for the 20,000-row upload and a 1,000-kick session: "
              f"{sent}; a value's round trip {answer * 1000:.0f} ms")
        assert all(b < 1_500_000 for b in sent), sent
        assert answer < 1.0
    finally:
        app.controls.c.seed.value = 0
        app.coaching.c.clear.value = True
        wait_for(lambda: not app.state.flown)
        other.close()
        app.coaching.notify_client = original


def test_uploaded_labels_and_bad_cells_are_shown_not_run(app):
    idle(app)
    text = (HEADER + "\n<b onmouseover=alert(1)>k1</b>,25,15,0,500,90\n"
            "k2,<script>x</script>,15,0,500,90\n")
    app.coaching.import_csv("s.csv", text.encode())
    try:
        wait_for(lambda: len(app.state.flown) == 1 and "skipped" in app.coaching.c.note.content,
                 what="the session's note")
        note = app.coaching.c.note.content
        assert "<b " not in note and "<script>" not in note
        assert "&lt;b onmouseover=alert(1)&gt;k1&lt;/b&gt;" in note and "&lt;script&gt;" in note
    finally:
        app.coaching.c.clear.value = True
        wait_for(lambda: not app.state.flown)
