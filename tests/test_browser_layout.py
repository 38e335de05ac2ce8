"""The layout in a real browser (issue 12, section 1): at a laptop's, a tablet's
landscape and a tablet's portrait size, every camera preset shows the ball, the
target and the wall inside the part of the canvas the control panel leaves free.

The app runs in this process, so the test reads each page's camera (pose, field of
view, canvas size) from its client handle after the browser has reported it, projects
the points with it, and checks them against the canvas's and the panels' boxes in the
page's DOM. It also measures the frame rate (requestAnimationFrame over 3 s, software
WebGL) and takes pictures of the solved kick on a laptop and a tablet (a temporary folder)."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
import viser

from app.gui.framing import key_points

pytestmark = pytest.mark.browser

from browser_kit import (  # noqa: E402
    ARGS,
    CANVAS_RECT_JS,
    CHROMIUM,
    PANEL_RECTS_JS,
    TMP_SHOTS,
    VIEWPORTS,
    fps,
    new_client,
    open_page,
    project,
    wait_until,
)

if not os.path.exists(CHROMIUM):
    pytest.skip("headless Chromium is missing: install it with `apt-get install -y chromium` "
                "(Debian) to run the browser tests", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="pip install playwright (the test extra) to run these")

PRESETS = ("Behind the ball", "Keeper", "Top", "Side")
EDGE_PX = 8  # a point this close to the canvas's edge counts as cut off


@pytest.fixture(scope="module")
def live():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    assert app.worker.request_solve()
    assert wait_until(lambda: app.state.best is not None and not app.state.solving, 60)
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield app, browser, f"http://127.0.0.1:{server.get_port()}"
        browser.close()
    app.stop()
    server.stop()


def framed_points(s) -> dict[str, np.ndarray]:
    """The ball, the target and the wall (its ends at the grass and at its top)."""
    pts = key_points(s, None)
    named = {"ball": pts[:1], "target": pts[1:2]}
    if s.wall is not None:
        named["wall"] = pts[6:10]
    return named


REPORTS: dict[int, dict] = {}  # client id: its browser's last camera report


def watch(client) -> None:
    """Keep what the browser itself reports (viser runs these callbacks only for the
    browser's camera messages, not for the server's own setters): the whole pose, the
    field of view and the canvas, copied at once, so that a test projects with one
    report's camera (the handle's state may be half another's meanwhile)."""
    def record(camera) -> None:
        st = camera._state
        REPORTS[client.client_id] = {
            "position": np.array(st.position), "look_at": np.array(st.look_at),
            "wxyz": np.array(st.wxyz), "fov": float(st.fov),
            "image_width": int(st.image_width), "image_height": int(st.image_height),
            "at": time.time()}

    client.camera.on_update(record)


def reported(client, sent_position, sent_look_at=None) -> bool:
    """The browser has applied the whole pose (where the camera is and where it looks)
    and reported its camera. Under load a report could carry the new position with the
    old orientation (the two are set one after the other), which once left the ball
    "behind the camera": a report counts only when both are the ones sent."""
    last = REPORTS.get(client.client_id)
    if last is None or not np.allclose(last["position"], sent_position, atol=0.02):
        return False
    return sent_look_at is None or np.allclose(last["look_at"], sent_look_at, atol=0.02)


def report_camera(client):
    """The browser's last report as a camera `project` reads (types.SimpleNamespace)."""
    from types import SimpleNamespace

    return SimpleNamespace(camera=SimpleNamespace(**REPORTS[client.client_id]))


def check_framed(page, client, s) -> dict[str, float]:
    """Every named point inside the canvas, clear of every panel; returns the smallest
    gap (px) from each named object to the free area's edge."""
    canvas = page.evaluate(CANVAS_RECT_JS)
    panels = page.evaluate(PANEL_RECTS_JS)
    left, top, right, bottom = canvas
    seen = report_camera(client)
    # The canvas in the DOM has the shape the report was made on (else it re-framed
    # since). Its shape, not its size: viser renders at a lower resolution when the
    # frame rate drops, and reports that (474 x 576 for a 632 x 768 canvas, measured).
    shown = (right - left) / (bottom - top)
    assert abs(shown - seen.camera.image_width / seen.camera.image_height) <= 0.01 * shown, \
        (canvas, REPORTS)
    gaps = {}
    for name, pts in framed_points(s).items():
        uvz = project(seen, pts)
        assert np.all(uvz[:, 2] > 0), f"{name} is behind the camera"
        xs = left + uvz[:, 0] * (right - left)
        ys = top + uvz[:, 1] * (bottom - top)
        gap = float(np.min(np.minimum.reduce([xs - left, right - xs, ys - top, bottom - ys])))
        for px, py in zip(xs, ys, strict=True):
            for pl, pt, pr, pb in panels:
                assert not (pl <= px <= pr and pt <= py <= pb), \
                    f"{name} at ({px:.0f}, {py:.0f}) lies under a panel {pl, pt, pr, pb}"
                gap = min(gap, max(pl - px, px - pr, pt - py, py - pb))
        assert gap >= EDGE_PX, f"{name} is {gap:.0f} px from the edge of the free canvas"
        gaps[name] = gap
    return gaps


def apply_preset(app, client, preset: str) -> None:
    """Send the preset and wait for the browser to report that pose. A browser already
    showing the pose (framed so when it connected, before `watch`) reports nothing, so
    the next attempts go through another preset first; a re-frame (the canvas settling
    beside the panel) may also replace a pose: it is sent again."""
    sent = None
    for detour in (None, "Top", "Side"):
        if detour is not None and detour != preset:
            app.framing.set_preset(detour, client)
            time.sleep(0.5)
        app.framing.set_preset(preset, client)
        sent = np.array(client.camera._state.position)
        look = np.array(client.camera._state.look_at)
        if wait_until(lambda sent=sent, look=look: reported(client, sent, look), 10):
            time.sleep(0.3)  # a report after it (the canvas settling) would re-frame
            if reported(client, sent, look):
                return
    raise AssertionError(f"the browser never reported the {preset} pose (sent {sent}, last "
                         f"report {REPORTS.get(client.client_id)})")


def test_every_preset_frames_the_situation_at_three_sizes(live, capsys):
    app, browser, url = live
    server = app.server
    results = []
    for name, (w, h, touch) in VIEWPORTS.items():
        known = set(server.get_clients())
        page = open_page(browser, url, (w, h), touch)
        client = new_client(server, known)
        watch(client)
        # The panel is docked (narrowed upright, issue 21: viser's folded rail had a
        # 36 x 15 px opener); framing follows the canvas it leaves, which the browser
        # reports once the dock has settled.
        time.sleep(2.0)
        assert app.framing.screen(client).size == (client.camera.image_width,
                                                   client.camera.image_height)
        canvas = page.evaluate(CANVAS_RECT_JS)
        panels = page.evaluate(PANEL_RECTS_JS)
        covered = max((r[2] - r[0] for r in panels), default=0)
        assert canvas[2] - canvas[0] + covered <= w + 2, "the canvas runs under the panel"
        if h > w:  # upright: the panel stays open, narrowed; the scene keeps over half
            assert covered <= 0.45 * w, f"the panel takes {covered:.0f} px of a portrait screen"
        for preset in PRESETS:
            apply_preset(app, client, preset)
            gaps = check_framed(page, client, app.state.scenario)
            results.append((name, preset, gaps))
        page.context.close()
    with capsys.disabled():
        for name, preset, gaps in results:
            print(f"\nframing {name:17s} {preset:16s} " +
                  ", ".join(f"{k} {v:.0f} px" for k, v in gaps.items()), end="")
        print()


def test_moving_the_ball_reframes_the_screen(live):
    app, browser, url = live
    server = app.server
    known = set(server.get_clients())
    page = open_page(browser, url, VIEWPORTS["laptop"][:2])
    client = new_client(server, known)
    watch(client)
    time.sleep(2.0)
    apply_preset(app, client, "Behind the ball")
    before = app.framing.frames
    c = app.controls.c
    try:
        c.ball_x.value = 26.0  # set from Python: the slider's own callback runs
        c.ball_y.value = 24.0
        assert wait_until(lambda: np.allclose(app.state.scenario.ball_position_m[:2],
                                              (26.0, 24.0)), 20)
        assert wait_until(lambda: app.framing.frames > before, 20), "no re-frame"
        sent = np.array(client.camera._state.position)
        look = np.array(client.camera._state.look_at)
        assert wait_until(lambda: reported(client, sent, look), 30)
        check_framed(page, client, app.state.scenario)
    finally:
        c.ball_x.value, c.ball_y.value = 22.0, 0.0  # put the default back
        wait_until(lambda: np.allclose(app.state.scenario.ball_position_m[:2], (22.0, 0.0)))
        page.context.close()


def test_frame_rate_and_pictures(live, capsys):
    """The frame rate with the scene, the solved kick replaying (software WebGL on a
    shared 2-core machine: printed, not asserted beyond drawing at all), and pictures
    of it on a laptop and a tablet."""
    app, browser, url = live
    server = app.server
    rates = {}

    def solved() -> bool:
        # The last page of the test before may have just closed, and with no screen
        # left the app cancels its solve: ask again until one is there.
        if app.state.best is None and not app.state.solving:
            app.worker.request_solve()
        return app.state.best is not None and not app.state.solving

    # The README's pictures are tests/test_browser.py's (the laptop, mid-solve) and
    # tests/test_player_view.py's (the player's tablet); these, the solved kick on a
    # coach's laptop and tablet, go to the temporary folder to look at.
    for name, shot in (("laptop", "laptop_result.png"), ("tablet landscape", "tablet.png")):
        w, h, touch = VIEWPORTS[name]
        known = set(server.get_clients())
        page = open_page(browser, url, (w, h), touch)
        client = new_client(server, known)
        watch(client)
        assert wait_until(solved, 60)
        time.sleep(2.0)
        apply_preset(app, client, "Behind the ball")
        rates[name] = max(fps(page) for _ in range(2))
        folder = TMP_SHOTS
        folder.mkdir(parents=True, exist_ok=True)
        page.add_style_tag(content="[class*='Notification'] { display: none !important; }")
        time.sleep(0.5)
        page.screenshot(path=str(folder / shot))
        page.context.close()
    with capsys.disabled():
        print("\nframe rate (requestAnimationFrame, 3 s): " +
              ", ".join(f"{k} {v:.1f} fps" for k, v in rates.items()))
    # The page draws (a frame rate is a benchmark's figure, benchmarks/frame_rate.py: a
    # floor of 2 fps failed here at 1.9 under a load average of 6, issue 29).
    assert min(rates.values()) > 0, rates
