"""Issue 29, items 3 and 4, in headless Chromium with touch: the coach's controls are a
finger's size on a tablet, the tablet's player view does not scroll sideways, and on a
phone the player view's first screen is the player's (Replay, the result and the strike
instruction, no Solve), in a bottom sheet as wide as the phone. One in-process server
and one browser for the file; the pictures go to a temporary folder (look at them)."""

from __future__ import annotations

import os

import pytest
import viser

pytestmark = pytest.mark.browser

from browser_kit import ARGS, CHROMIUM, TMP_SHOTS, new_client  # noqa: E402

if not os.path.exists(CHROMIUM):
    pytest.skip("headless Chromium is missing: install it with `apt-get install -y chromium` "
                "(Debian) to run the browser tests", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="pip install playwright (the test extra) to run these")

TABLET = (768, 1024)
PHONE = (390, 844)
FINGER_PX = 44
# The visible buttons by their text: [top, height].
BUTTONS_JS = """() => Object.fromEntries([...document.querySelectorAll('button')]
  .filter(e => e.getBoundingClientRect().width > 0 && e.innerText.trim())
  .map(e => [e.innerText.trim(), [e.getBoundingClientRect().top,
                                  e.getBoundingClientRect().height]]))"""
CONTROLS_JS = """() => { const vis = e => e.getBoundingClientRect().width > 0;
  return { checkboxes: [...document.querySelectorAll('.mantine-Checkbox-input')].filter(vis)
             .map(e => Math.min(e.getBoundingClientRect().width,
                                e.getBoundingClientRect().height)),
           thumbs: [...document.querySelectorAll('.mantine-Slider-thumb')].filter(vis)
             .map(e => parseFloat(getComputedStyle(e, '::before').width)),
           inputs: [...document.querySelectorAll('.mantine-ScrollArea-content input')]
             .filter(e => vis(e) && e.type !== 'checkbox')
             .map(e => e.getBoundingClientRect().height) }; }"""
SIDEWAYS_JS = """() => [document.documentElement.scrollWidth - window.innerWidth,
  ...[...document.querySelectorAll('.mantine-ScrollArea-viewport')]
     .map(e => e.scrollWidth - e.clientWidth)]"""
SHEET_JS = """() => { const p = [...document.querySelectorAll('.mantine-Paper-root')]
  .find(e => e.querySelector(':scope > div > .mantine-ScrollArea-root'));
  const r = p.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; }"""
LINE_JS = """(word) => { const e = [...document.querySelectorAll('li, h1, h2, h3')]
  .find(e => e.innerText.startsWith(word) && e.getBoundingClientRect().width > 0);
  return e ? [e.getBoundingClientRect().top, e.getBoundingClientRect().bottom] : null; }"""


@pytest.fixture(scope="module")
def served():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default", start=False)  # the shipped kick is drawn: no kernel
    yield app, f"http://127.0.0.1:{server.get_port()}"
    server.stop()


@pytest.fixture(scope="module")
def url(served):
    return served[1]


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def touch_page(browser, url, size):
    context = browser.new_context(viewport={"width": size[0], "height": size[1]},
                                  has_touch=True)
    page = context.new_page()
    page.goto(url)
    page.wait_for_function("document.body.innerText.includes('km/h') && "
                           "document.body.innerText.includes('Player view')", timeout=60000)
    # The coach's style block is in (its 44 px buttons): the panel has settled.
    page.wait_for_function("[...document.querySelectorAll('button')].some(e => "
                           "e.innerText.trim() === 'Solve' && "
                           "e.getBoundingClientRect().height >= 44)", timeout=30000)
    page.add_style_tag(content=".mantine-Notification-root { visibility: hidden !important; }")
    return context, page


def to_player(page):
    page.get_by_role("button", name="Player view (this screen)").tap(timeout=30000)
    page.wait_for_function("[...document.querySelectorAll('button')].some(e => "
                           "e.innerText.trim() === 'Replay' && "
                           "e.getBoundingClientRect().width > 0) && "
                           "document.body.innerText.includes('Player view.')", timeout=30000)
    page.wait_for_timeout(1500)  # the panel's width and the card settle


@pytest.fixture(scope="module")
def tablet(browser, url):
    """One upright touch tablet for the file's two tablet tests (a page takes 10-30 s to
    load here): the coach's screen first, then its player view."""
    context, page = touch_page(browser, url, TABLET)
    yield page
    context.close()


def test_the_coachs_controls_are_a_fingers_size_on_a_tablet(tablet):
    page = tablet
    assert page.evaluate("matchMedia('(pointer: coarse)').matches")  # a touch screen
    buttons = page.evaluate(BUTTONS_JS)
    for name in ("Solve", "Stop", "Player view (this screen)"):
        assert buttons[name][1] >= FINGER_PX, (name, buttons[name])
    small = {k: v for k, v in buttons.items() if v[1] < FINGER_PX}
    assert not small, small  # every visible button of the panel
    c = page.evaluate(CONTROLS_JS)
    assert c["checkboxes"] and min(c["checkboxes"]) >= FINGER_PX, c
    assert c["thumbs"] and min(c["thumbs"]) >= FINGER_PX, c  # the thumb's hit area
    assert c["inputs"] and min(c["inputs"]) >= FINGER_PX, c
    page.screenshot(path=str(TMP_SHOTS / "touch_tablet_coach.png"))


def test_the_tablets_player_view_does_not_scroll_sideways(tablet):
    page = tablet
    if "Replay" not in page.evaluate(BUTTONS_JS):
        to_player(page)
    assert max(page.evaluate(SIDEWAYS_JS)) <= 0
    buttons = page.evaluate(BUTTONS_JS)
    assert "Solve" not in buttons and buttons["Replay"][1] >= 48
    strike = page.evaluate(LINE_JS, "Strike")
    assert strike is not None and strike[1] <= TABLET[1]
    page.screenshot(path=str(TMP_SHOTS / "touch_tablet_player.png"))


def test_a_phones_player_view_is_the_players_first_screen(browser, served):
    from app.gui.framing import PHONE_WINDOW

    app, url = served
    known = set(app.server.get_clients())
    context, page = touch_page(browser, url, PHONE)
    try:
        client = new_client(app.server, known)
        left, top, width, _ = page.evaluate(SHEET_JS)
        assert left == 0 and width == PHONE[0]  # the coach's sheet is the phone's width
        to_player(page)
        left, top, width, _ = page.evaluate(SHEET_JS)
        assert left == 0 and width == PHONE[0]
        buttons = page.evaluate(BUTTONS_JS)
        assert "Solve" not in buttons and "Stop" not in buttons  # the coach's are gone
        assert top < buttons["Replay"][0] and sum(buttons["Replay"]) <= PHONE[1]
        title = page.evaluate(LINE_JS, "GOAL")
        strike = page.evaluate(LINE_JS, "Strike")
        assert title is not None and strike is not None
        assert top < title[0] and strike[1] <= PHONE[1]  # on the first screen, no scroll
        assert max(page.evaluate(SIDEWAYS_JS)) <= 0
        # The scene is still framed above the sheet, which now holds the player's panel.
        assert app.framing.window(client) == PHONE_WINDOW
        page.screenshot(path=str(TMP_SHOTS / "touch_phone_player.png"))
        # And back: the coach's controls return, the player's go.
        page.get_by_role("button", name="Coach view (this screen)").tap(timeout=30000)
        page.wait_for_function("[...document.querySelectorAll('button')].some(e => "
                               "e.innerText.trim() === 'Solve' && "
                               "e.getBoundingClientRect().width > 0)", timeout=30000)
        assert "Replay" not in page.evaluate(BUTTONS_JS)
    finally:
        context.close()
