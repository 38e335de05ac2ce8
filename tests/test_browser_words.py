"""The result card, honest inputs and a large upload in a real browser (issue 12,
sections 2, 4 and 7): the card's words in the panel and in the scene (a tablet with
the panel minimised still sees it), the stale-result rule while a solve streams,
a bad typed value's message below its field, and a 20,000-row CSV uploaded from
the page, with the bytes the page is sent counted.

The app runs in this process (tests/browser_kit.py), one server and one browser for
the module; the pages are a laptop (1280x800) and an upright tablet (768x1024)."""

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

HEADER = "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg"
LABEL_JS = """() => { const n = window.__viserSceneTree.getState()['/card'];
  return n ? [n.message.props.text, n.visibility ?? null] : null; }"""


@pytest.fixture(scope="module")
def live():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        known = set(server.get_clients())
        w, h, _ = VIEWPORTS["laptop"]
        page = open_page(browser, f"http://127.0.0.1:{server.get_port()}", (w, h))
        client = new_client(server, known)
        yield app, browser, page, client, f"http://127.0.0.1:{server.get_port()}"
        browser.close()
    app.stop()
    server.stop()


def field(page, label: str):
    return page.locator(f"label:text-is('{label}')").locator(
        "xpath=ancestor::*[contains(@class,'Flex-root')][1]").locator(
        "input:not([type=hidden])").first


def open_folder(page, name: str) -> None:
    page.get_by_text(name, exact=True).first.click()
    time.sleep(0.3)


def body(page) -> str:
    return page.inner_text("body")


def test_the_card_speaks_in_words_in_the_panel_and_in_the_scene(live):
    app, browser, page, client, url = live
    page.get_by_role("button", name="Solve").click()
    page.wait_for_function("document.body.innerText.includes('GOAL, top-left corner')",
                           timeout=60000)
    wait_until(lambda: not app.state.solving, 30)
    text = body(page)
    assert "km/h" in text and "Strike:" in text
    assert "laces" in text or "inside of the" in text  # the foot surface, in words
    # The physics is under Advanced (closed): no cost, no log10 plot title on screen.
    assert "cost Pi" not in text and "log10" not in text and "Spin-axis tilt" not in text
    label = page.evaluate(LABEL_JS)
    assert label is not None and label[0].startswith("GOAL, top-left corner")
    assert "km/h" in label[0]
    # An upright tablet: the panel stays open, narrowed (issue 21), and the card is still
    # in the scene, inside the canvas as its camera sees it.
    known = set(app.server.get_clients())
    w, h, touch = VIEWPORTS["tablet portrait"]
    tablet = open_page(browser, url, (w, h), touch)
    tc = new_client(app.server, known)
    tablet.wait_for_function(f"({LABEL_JS})() && ({LABEL_JS})()[0].startsWith('GOAL')",
                             timeout=30000)
    time.sleep(1.0)  # the framing settles on the tablet's canvas
    u, v, depth = project(tc, np.array([app.view.label.position]))[0]
    assert depth > 0 and 0.0 <= u <= 1.0 and 0.0 <= v <= 1.0, (u, v, depth)
    left, top, right, bottom = tablet.evaluate(CANVAS_RECT_JS)
    assert right - left > 0.55 * w  # the narrowed panel leaves the scene over half the width
    tablet.context.close()


def test_a_stale_result_greys_out_and_a_moved_slider_never_says_press_solve(live):
    app, browser, page, client, url = live
    c = app.controls.c
    wait_until(lambda: not app.state.solving and not app.view.pending, 60)
    assert app.state.best is not None
    c.method.value = "paper"
    c.generations.value = 4000  # long enough to watch
    try:
        page.get_by_role("button", name="Solve").click()
        page.wait_for_function("document.body.innerText.includes('greyed') || "
                               "document.body.innerText.includes('Best so far')", timeout=30000)
        seen = body(page)
        if "greyed" in seen:  # the old card, greyed (opacity), until the first kick streams
            opacity = page.evaluate("""() => [...document.querySelectorAll('div')]
                .filter(d => d.style && d.style.opacity === '0.45').length""")
            assert opacity >= 1
        page.wait_for_function("document.body.innerText.includes('Best so far: ')",
                               timeout=60000)
        c.target_y.value = 1.8  # a slider moved mid-solve
        t0 = time.perf_counter()
        texts = []
        while time.perf_counter() - t0 < 3.0:
            texts.append((app.state.solving, body(page)))
            time.sleep(0.1)
        assert all("Press Solve to find the kick" not in t for solving, t in texts if solving)
        assert any("Solving this situation" in t or "Best so far" in t for _, t in texts)
    finally:
        app.worker.request_cancel()
        wait_until(lambda: not app.state.solving, 30)
        c.method.value = "default"
        c.generations.value = 500
        c.target_y.value = -2.9
        wait_until(lambda: not app.state.solving and not app.view.pending, 60)


def test_a_bad_typed_value_says_the_limit_and_the_field_shows_the_value_used(live):
    app, browser, page, client, url = live
    open_folder(page, "Advanced")
    gens = field(page, "Generations")
    gens.fill("1e9")
    page.wait_for_function("document.body.innerText.includes("
                           "'1,000,000,000 is above the most (at most 100,000); using 500')",
                           timeout=20000)
    assert app.state.generations == 500
    page.wait_for_function("""() => { const l = [...document.querySelectorAll('label')]
        .find(e => e.textContent === 'Generations');
        const i = l.closest('[class*=Flex-root]').querySelector('input');
        return i.value === '500'; }""", timeout=10000)
    seed = field(page, "Seed")
    seed.fill("abc")
    page.wait_for_function("document.body.innerText.includes(\"'abc' is not a number\")",
                           timeout=20000)
    wait_until(lambda: seed.input_value() == "0", 10)
    assert seed.input_value() == "0"  # the field comes back with the value in use
    # A slider's box: the wall 1 m from the ball (the least is 3 m).
    box = field(page, "Wall distance (m)")
    box.fill("1")
    box.press("Enter")
    page.wait_for_function("document.body.innerText.includes("
                           "'1 m is below the least, 3 m; using 9.55 m')", timeout=20000)
    assert app.state.wall_layout.distance_m == pytest.approx(9.55)  # the default's wall
    wait_until(lambda: box.input_value() == "9.55", 10)
    assert box.input_value() == "9.55"


def test_a_20000_row_csv_is_refused_with_a_message_and_the_page_stays_light(live, tmp_path):
    app, browser, page, client, url = live
    received = [0]

    def on_ws(ws):
        ws.on("framereceived", lambda payload: received.__setitem__(
            0, received[0] + len(payload if isinstance(payload, (bytes, str)) else b"")))

    # A fresh page, so that every byte it is sent is counted from the start.
    ctx = browser.new_context(viewport={"width": 1280, "height": 800})
    fresh = ctx.new_page()
    fresh.on("websocket", on_ws)
    fresh.goto(url)
    fresh.wait_for_function("document.body.innerText.includes('Solve')", timeout=60000)
    fresh.add_style_tag(content=".mantine-Notification-root { visibility: hidden !important; }")
    time.sleep(1.0)
    start = received[0]
    rows = [f"k{i},{20 + i % 10},{12 + i % 7},{-3 + i % 5},{400 + i % 300},{80 + i % 40}"
            for i in range(20_000)]
    big = tmp_path / "big.csv"
    big.write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    open_folder(fresh, "Measured kicks")
    t0 = time.perf_counter()
    fresh.locator("input[type=file]").first.set_input_files(str(big))
    fresh.wait_for_function("document.body.innerText.includes('big.csv has 20,000 kicks')",
                            timeout=60000)
    refused_s = time.perf_counter() - t0
    assert not app.state.measured
    # A full session of 1,000 kicks: flown, 250 drawn, the page sent well under 1.5 MB.
    full = tmp_path / "full.csv"
    full.write_text(HEADER + "\n" + "\n".join(rows[:1000]) + "\n")
    fresh.locator("input[type=file]").first.set_input_files(str(full))
    fresh.wait_for_function("document.body.innerText.includes('the last 250 are drawn')",
                            timeout=120000)
    time.sleep(1.0)
    sent = received[0] - start
    frames = fps(fresh, 3.0)  # with the session drawn (software WebGL)
    # Still responsive: a button pressed in the page is answered at once.
    t1 = time.perf_counter()
    fresh.get_by_role("button", name="Clear session").click()
    click_s = time.perf_counter() - t1  # Playwright waits for the button to hold still
    wait_until(lambda: not app.state.measured, 30, step=0.02)
    server_s = time.perf_counter() - t1
    fresh.wait_for_function("document.body.innerText.includes('No measured kicks yet')",
                            timeout=20000)
    answer_s = time.perf_counter() - t1
    print(f"browser: 20,000 rows refused in {refused_s:.1f} s; {sent:,} bytes sent to the page "
          f"for the refusal and a 1,000-kick session; Clear clicked after {click_s:.2f} s, "
          f"reached the server {server_s - click_s:.2f} s later, the page's note "
          f"{answer_s - server_s:.2f} s after that; {frames:.0f} frames/s with the session drawn")
    assert sent < 1_500_000, sent
    # The server answers at once; the page's own pace (software WebGL on two shared
    # cores) is what the generous bounds allow for.
    assert server_s - click_s < 2.0
    assert refused_s < 30.0 and answer_s < 30.0
    ctx.close()


def test_the_demo_button_plays_a_famous_kick_for_the_page(live):
    app, browser, page, client, url = live
    app.controls.demo.hold_s = 2.0
    open_folder(page, "Demo")
    page.get_by_role("button", name="Demo", exact=True).click()
    try:
        page.wait_for_function("document.body.innerText.includes("
                               "'Roberto Carlos v France, 1997 (reconstructed): GOAL')",
                               timeout=60000)
        text = body(page)
        assert "Published: 35 m out" in text and "Estimated here:" in text
        label = page.evaluate(LABEL_JS)
        assert label is not None and label[0].startswith("GOAL")
        assert page.get_by_role("button", name="Stop demo").is_visible()
    finally:
        page.get_by_role("button", name="Stop demo").click()
        wait_until(lambda: not app.controls.demo.running, 30)
        wait_until(lambda: not app.state.solving, 60)
    assert not app.controls.demo.running
