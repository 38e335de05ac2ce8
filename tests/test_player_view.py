"""The player view and the coach's lock (issue 12, section 3).

Over raw websockets (as a crafted page would send): while the coach's screen holds
the lock, another screen's change of the situation is dropped on the server, the
coach's goes through, and the lock goes with the coach's screen; a screen in the
player view never changes the situation, not even by dragging the target, but may
use the replay and the camera. In headless Chromium: the player view's touch targets
are at least 44 px, and taps on it leave the coach's situation as it was."""

from __future__ import annotations

import os
import threading
import time

import msgspec
import numpy as np
import pytest
import viser
from browser_kit import ARGS, CHROMIUM, SHOTS, new_client, open_page, wait_until
from viser import _messages
from websockets.sync.client import connect


class RawClient:
    """A websocket client that speaks viser's protocol, as a crafted page would."""

    def __init__(self, server):
        known = set(server.get_clients())
        self.ws = connect(f"ws://127.0.0.1:{server.get_port()}",
                          subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
        self.stop = threading.Event()
        self.send(_messages.ViewerCameraMessage((1, 0, 0, 0), (30, 0, 3), 1.0, 0.01, 1000.0,
                                                480, 640, (0, 0, 1), (0, 0, 1)))
        threading.Thread(target=self.drain, daemon=True).start()
        assert wait_until(lambda: set(server.get_clients()) - known, 10)
        self.id = (set(server.get_clients()) - known).pop()

    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set(self, handle, value) -> None:
        self.send(_messages.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def drain(self) -> None:
        while not self.stop.is_set():
            try:
                self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return

    def close(self) -> None:
        self.stop.set()
        self.ws.close()


@pytest.fixture(scope="module")
def app():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    yield a
    a.stop()
    server.stop()


def coach_controls(app, client_id):
    assert wait_until(lambda: client_id in app.player_views.coaches, 10)
    return app.player_views.coaches[client_id]


def settle() -> None:
    time.sleep(0.6)  # viser's callbacks run in its thread pool


def test_the_lock_keeps_other_screens_off_the_situation(app):
    c = app.controls.c
    coach, other = RawClient(app.server), RawClient(app.server)
    try:
        version = app.state.version
        coach.set(coach_controls(app, coach.id).lock, True)
        assert wait_until(lambda: app.roles.holder == coach.id, 10)
        refused_before = sum(cid == other.id for cid, _ in app.roles.refused)
        other.set(c.wall_distance, 12.0)  # refused: not the coach's screen
        other.set(c.target_z, 0.5)
        # Both refusals are recorded (viser's pool may take them in either order).
        assert wait_until(lambda: sum(cid == other.id for cid, _ in app.roles.refused)
                          >= refused_before + 2, 10)
        settle()
        assert app.state.version == version
        assert c.wall_distance.value != 12.0
        assert any(cid == other.id for cid, _ in app.roles.refused)
        # Another screen cannot take the lock either.
        other.set(coach_controls(app, other.id).lock, True)
        settle()
        assert app.roles.holder == coach.id
        coach.set(c.wall_distance, 11.0)  # the coach's own change goes through
        assert wait_until(lambda: abs(app.state.wall_layout.distance_m - 11.0) < 1e-9, 10)
        # Free controls stay free: the camera and the replay speed.
        other.set(c.slow, "1/4 speed")
        assert wait_until(lambda: app.state.slow_motion == 0.25, 10)
        coach.close()  # the lock goes with the coach's screen
        assert wait_until(lambda: app.roles.holder is None, 10)
        other.set(c.wall_distance, 10.0)
        assert wait_until(lambda: abs(app.state.wall_layout.distance_m - 10.0) < 1e-9, 10)
    finally:
        other.close()
        c.wall_distance.value = 9.15
        c.slow.value = "real time"


def test_a_player_screen_never_changes_the_situation(app):
    c = app.controls.c
    player = RawClient(app.server)
    try:
        coach_controls(app, player.id)
        client = app.server.get_clients()[player.id]
        app.player_views.choose_player(client)
        assert wait_until(lambda: player.id in app.player_views.players, 10)
        assert not app.roles.may_change(player.id)
        s = app.state.scenario
        version = app.state.version
        player.set(c.wall_on, False)
        player.set(c.ball_x, 30.0)
        # Dragging the target's handle in the goal mouth.
        player.send(_messages.TransformControlsDragStartMessage("/target_drag"))
        player.send(_messages.TransformControlsUpdateMessage(
            "/target_drag", (1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.5)))
        player.send(_messages.TransformControlsDragEndMessage("/target_drag"))
        settle()
        assert app.state.version == version and app.state.scenario == s
        assert np.allclose(app.scene.target_drag.position, s.target_m)
        # The player's own panel: replay and slow motion work.
        p = app.player_views.players[player.id]
        player.send(_messages.GuiUpdateMessage(p.slow._impl.uuid, {"value": "1/10"}))
        assert wait_until(lambda: app.state.slow_motion == 0.1, 10)
        assert app.state.scenario == s
    finally:
        player.close()
        app.state.slow_motion = 1.0
    assert wait_until(lambda: player.id not in app.roles.players, 10)


# --------------------------------------------------------------------------- browser
browser_only = pytest.mark.skipif(not os.path.exists(CHROMIUM),
                                  reason="headless Chromium is missing: apt-get install -y "
                                         "chromium (Debian) runs the browser tests")

TARGETS_JS = """() => [...document.querySelectorAll(
    'button, input:not([type=hidden]), [role=button], [role=tab], [role=radio], select')]
  .filter(e => { const r = e.getBoundingClientRect(); const s = getComputedStyle(e);
                 return r.width > 0 && r.height > 0 && s.visibility !== 'hidden'; })
  .map(e => { const r = e.getBoundingClientRect();
              return [e.innerText || e.getAttribute('aria-label') || e.type || e.tagName,
                      r.width, r.height]; })"""


@pytest.mark.browser
@browser_only
def test_the_player_view_on_a_tablet(app, capsys):
    sync_api = pytest.importorskip("playwright.sync_api")
    server = app.server
    assert app.worker.request_solve()
    assert wait_until(lambda: app.state.best is not None and not app.state.solving, 60)
    url = f"http://127.0.0.1:{server.get_port()}"
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        known = set(server.get_clients())
        tablet = open_page(browser, url, (1024, 768), touch=True)
        client = new_client(server, known)
        tablet.get_by_role("button", name="Player view (this screen)").tap(timeout=60000)
        tablet.wait_for_function("document.body.innerText.includes('Player view.')",
                                 timeout=30000)
        assert client.client_id in app.roles.players
        time.sleep(1.5)
        targets = tablet.evaluate(TARGETS_JS)
        small = [t for t in targets if min(t[1], t[2]) < 44]
        with capsys.disabled():
            print(f"\nplayer view: {len(targets)} touch targets, the smallest "
                  f"{min(min(t[1], t[2]) for t in targets):.0f} px")
        assert len(targets) >= 8 and not small, small
        # The card is there, large.
        card = tablet.locator(".freekick-player-card")
        assert card.count() == 1 and float(card.evaluate(
            "e => parseFloat(getComputedStyle(e).fontSize)")) >= 20
        SHOTS.mkdir(parents=True, exist_ok=True)
        tablet.screenshot(path=str(SHOTS / "tablet_player.png"))
        # Taps everywhere on the player's panel leave the coach's situation alone.
        s, version = app.state.scenario, app.state.version
        measured = len(app.state.measured)
        for name in ("Replay", "Follow the ball", "Behind the ball", "Add measured kick"):
            tablet.get_by_role("button", name=name).last.tap()
            time.sleep(0.5)
        tablet.get_by_role("button", name="1/4").tap()
        time.sleep(1.5)
        assert app.state.scenario == s and app.state.version == version
        assert wait_until(lambda: len(app.state.measured) == measured + 1, 10)
        assert app.state.slow_motion == 0.25
        browser.close()
    app.state.slow_motion = 1.0


@pytest.fixture
def quiet_app():
    """An app whose worker and animator do not run: nothing but the test draws."""
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default", start=False)
    yield a
    a.stop()
    server.stop()


def test_goal_line_dots_keep_their_size_in_pixels(quiet_app):
    """viser sizes points in metres; each screen gets its own cloud sized for its
    camera, so a dot is DOT_PX pixels near the goal and far from it."""
    import math

    from app.gui.framing import DOT_PX, DOT_RESIZE

    app = quiet_app
    screen = RawClient(app.server)
    try:
        crossings = np.array([[-2.0, 1.0], [0.5, 2.2], [3.0, 0.3]])
        app.scene.show_robustness(crossings, np.array([0, 6, 2]), None)
        sizes = {}
        for distance in (25.0, 5.0):
            position = (distance, 0.0, app.state.scenario.goal_height_m / 2)
            screen.send(_messages.ViewerCameraMessage(
                (1, 0, 0, 0), position, 1.0, 0.01, 1000.0, 480, 640, (0, 0, 1.2),
                (0, 0, 1)))
            sc = app.framing.screen(app.server.get_clients()[screen.id])
            # Re-sized once the distance has changed by more than DOT_RESIZE.
            assert wait_until(lambda d=distance, sc=sc: sc.dots is not None
                              and abs(sc.dot_distance - d) <= DOT_RESIZE * d, 10)
            time.sleep(0.5)  # the camera callbacks of both reports have run
            sizes[distance] = sc.dots.point_size
            # viser's vertex shader: point_size / tan(fov / 2) * height / depth pixels
            px = sizes[distance] / math.tan(0.5) * 480 / distance
            assert DOT_PX / (1 + DOT_RESIZE) <= px <= DOT_PX * (1 + DOT_RESIZE)
            assert len(sc.dots.points) == 3
        assert 5.0 / 1.4 < sizes[25.0] / sizes[5.0] < 5.0 * 1.4
        app.scene.show_robustness(None, None, None)  # cleared: the screen's cloud goes
        assert wait_until(lambda: sc.dots is None, 10)
    finally:
        screen.close()
