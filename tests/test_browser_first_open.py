"""Issue 21: the first open shows a kick. The app solves the opening situation at
start-up (after warm-up), so a fresh page, on any screen, opens on the solved flight
and its card without a tap. On an upright tablet (768 x 1024, touch) the panel stays
open beside the scene with the card's strike instruction in view, and the player view
is one tap away; on a phone (390 x 844, touch) viser's bottom sheet leaves the ball and
the goal in view. Headless Chromium; the pictures go to a temporary folder."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
import viser

pytestmark = pytest.mark.browser

from browser_kit import (  # noqa: E402
    ARGS,
    CANVAS_RECT_JS,
    CHROMIUM,
    PANEL_RECTS_JS,
    TMP_SHOTS,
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

TABLET = (768, 1024)
PHONE = (390, 844)
TOUCH_PX = 44  # the smallest touch target (Apple's 44 pt, Google's 48 dp)
BEST_JS = """() => { const n = window.__viserSceneTree.getState()['/flight/best'];
  return n ? n.message.props.points.length : 0; }"""
# The element holding the text, its box in the page's pixels.
TEXT_BOX_JS = """(word) => { const hits = [...document.querySelectorAll('li, p, div, span')]
  .filter(e => e.childElementCount <= 2 && e.innerText && e.innerText.startsWith(word))
  .map(e => e.getBoundingClientRect()).filter(r => r.width > 0 && r.height > 0);
  return hits.length ? [hits[0].left, hits[0].top, hits[0].right, hits[0].bottom] : null; }"""
# viser's bottom sheet: the fixed paper at the screen's bottom right, and its handle.
SHEET_JS = """() => { const s = [...document.querySelectorAll('div')].filter(e => {
    const c = getComputedStyle(e); return c.position === 'fixed' && c.bottom === '0px'
      && c.right === '0px' && e.getBoundingClientRect().height > 40; });
  if (!s.length) return null;
  const r = s[0].getBoundingClientRect();
  return [r.left, r.top, r.right, r.bottom]; }"""
HANDLE_JS = """() => { const e = [...document.querySelectorAll('div')].find(d =>
    d.style.cursor === 'pointer' && d.innerText && d.innerText.includes('Connected'));
  if (!e) return null; const r = e.getBoundingClientRect();
  return [r.left, r.top, r.right, r.bottom]; }"""


@pytest.fixture(scope="module")
def live():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    t0 = time.perf_counter()
    app = build_app(server, "default")  # nobody presses Solve in this file
    started_s = time.perf_counter() - t0
    assert app.state.best is not None and not app.state.solving
    assert app.state.best.scored
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield app, browser, f"http://127.0.0.1:{server.get_port()}", started_s
        browser.close()
    app.stop()
    server.stop()


def situation_points(app) -> np.ndarray:
    """The ball and the goal's four corners."""
    s = app.state.scenario
    w, h = s.goal_width_m / 2, s.goal_height_m
    return np.array([s.ball_position_m, (0, -w, 0), (0, w, 0), (0, -w, h), (0, w, h)])


def in_page(app, client, page) -> np.ndarray:
    """The ball and the goal's corners in the page's pixels."""
    left, top, right, bottom = page.evaluate(CANVAS_RECT_JS)
    uv = project(client, situation_points(app))
    assert (uv[:, 2] > 0).all(), "behind the camera"
    return np.column_stack([left + uv[:, 0] * (right - left), top + uv[:, 1] * (bottom - top)])


def settle(client, seconds: float = 2.0) -> None:
    """Wait until the camera has not moved for a second (the framing has settled)."""
    last, still = None, 0.0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 15 and still < seconds:
        pose = (tuple(np.round(client.camera.position, 3)), client.camera.image_width)
        still = still + 0.25 if pose == last else 0.0
        last = pose
        time.sleep(0.25)


def test_a_fresh_page_opens_on_the_solved_kick(live, capsys):
    app, browser, url, started_s = live
    page = open_page(browser, url, (1280, 800))
    page.wait_for_function("document.body.innerText.includes('GOAL, top-left corner')",
                           timeout=60000)
    text = page.inner_text("body")
    assert "Press Solve" not in text and "Strike" in text
    assert page.evaluate(BEST_JS) > 10  # the flight is drawn
    page.context.close()
    with capsys.disabled():
        print(f"\nfirst open: the app warmed up and solved the default kick in "
              f"{started_s:.1f} s")


def test_an_upright_tablet_shows_the_strike_without_a_tap(live, capsys):
    app, browser, url, _ = live
    known = set(app.server.get_clients())
    page = open_page(browser, url, TABLET, touch=True)
    client = new_client(app.server, known)
    page.wait_for_function("document.body.innerText.includes('GOAL, top-left corner')",
                           timeout=60000)
    settle(client)
    w, h = TABLET
    # The panel is open beside the scene (not folded to a 36 px rail), narrowed so the
    # scene keeps over half the width, and the canvas is not under it.
    panels = page.evaluate(PANEL_RECTS_JS)
    canvas = page.evaluate(CANVAS_RECT_JS)
    covered = max(r[2] - r[0] for r in panels)
    assert 250 <= covered <= 0.45 * w, covered
    assert canvas[2] - canvas[0] + covered <= w + 2
    # No tap: the card's strike instruction and Solve are on the screen.
    strike = page.evaluate(TEXT_BOX_JS, "Strike")
    assert strike is not None and 0 <= strike[1] and strike[3] <= h and strike[0] >= canvas[2]
    solve = page.get_by_role("button", name="Solve").bounding_box()
    assert solve is not None and solve["y"] + solve["height"] <= h
    # The ball and the goal are in the scene beside the panel.
    pts = in_page(app, client, page)
    assert (pts[:, 0] > canvas[0]).all() and (pts[:, 0] < canvas[2]).all(), pts
    assert (pts[:, 1] > canvas[1]).all() and (pts[:, 1] < canvas[3]).all(), pts
    page.screenshot(path=str(TMP_SHOTS / "first_open_tablet_portrait.png"))
    # The player's own screen is one tap away, its strike in large type.
    taps = 0
    page.get_by_role("button", name="Player view (this screen)").tap()
    taps += 1
    card = page.locator(".freekick-player-card")
    card.wait_for(timeout=30000)
    assert "Strike" in card.inner_text() and taps <= 3
    box = page.get_by_role("button", name="Replay").bounding_box()
    assert box is not None and box["height"] >= TOUCH_PX
    page.screenshot(path=str(TMP_SHOTS / "first_open_tablet_player.png"))
    page.context.close()
    with capsys.disabled():
        print(f"\ntablet 768x1024: panel {covered:.0f} px open, strike in view with 0 taps, "
              f"the player view in {taps}")


def test_a_phone_sheet_leaves_the_ball_and_the_goal_in_view(live, capsys):
    app, browser, url, _ = live
    known = set(app.server.get_clients())
    page = open_page(browser, url, PHONE, touch=True)
    client = new_client(app.server, known)
    page.wait_for_function("document.body.innerText.includes('GOAL, top-left corner')",
                           timeout=60000)
    settle(client)
    w, h = PHONE
    sheet = page.evaluate(SHEET_JS)
    assert sheet is not None, "no bottom sheet"
    assert sheet[1] > 0.3 * h  # open, at most 70 % of the screen
    pts = in_page(app, client, page)
    # Every point on the screen and none under the sheet.
    assert ((pts[:, 0] >= 0) & (pts[:, 0] <= w) & (pts[:, 1] >= 0) & (pts[:, 1] <= h)).all()
    under = (pts[:, 0] >= sheet[0]) & (pts[:, 1] >= sheet[1])
    assert not under.any(), (pts, sheet)
    # The strike instruction is in the open sheet, and the sheet's handle is a finger's
    # target that folds it away in one tap.
    strike = page.evaluate(TEXT_BOX_JS, "Strike")
    assert strike is not None and strike[3] <= h
    handle = page.evaluate(HANDLE_JS)
    assert handle is not None and handle[3] - handle[1] >= TOUCH_PX
    page.screenshot(path=str(TMP_SHOTS / "first_open_phone.png"))
    page.touchscreen.tap((handle[0] + handle[2]) / 2, (handle[1] + handle[3]) / 2)
    assert wait_until(lambda: page.evaluate(SHEET_JS)[1] > h - 80, 5)
    page.screenshot(path=str(TMP_SHOTS / "first_open_phone_folded.png"))
    page.context.close()
    with capsys.disabled():
        print(f"\nphone 390x844: sheet from y {sheet[1]:.0f} px; ball at y {pts[0, 1]:.0f}, "
              f"goal {pts[1:, 1].min():.0f}-{pts[1:, 1].max():.0f} px")
