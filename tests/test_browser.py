"""End to end in a real browser: `freekick serve` in a subprocess, headless
Chromium (Debian's package) driven by Playwright, a coach's laptop and a
player's tablet on the same solve."""

import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
# A test run writes its screenshots to a temporary folder, so it leaves the checkout
# clean; the README's pictures are refreshed on purpose:
#     FREEKICK_SCREENSHOTS=docs python -m pytest tests/test_browser.py
DOCS = Path(__file__).resolve().parent.parent / "docs"
SHOTS = DOCS if os.environ.get("FREEKICK_SCREENSHOTS") == "docs" else Path(
    tempfile.gettempdir()) / "freekick-screenshots"
SCREENSHOT = SHOTS / "screenshot.png"

pytestmark = pytest.mark.browser

if not os.path.exists(CHROMIUM):
    pytest.skip("headless Chromium is missing: install it with `apt-get install -y chromium` "
                "(Debian) to run the browser tests", allow_module_level=True)
playwright = pytest.importorskip("playwright.sync_api",
                                 reason="pip install playwright (the test extra) to run these")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def served():
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    t0 = time.perf_counter()
    lines = []
    while time.perf_counter() - t0 < 120:
        line = proc.stdout.readline()
        lines.append(line)
        if "open http://" in line:
            break
        if proc.poll() is not None:
            pytest.fail("freekick serve exited:\n" + "".join(lines))
    else:
        proc.kill()
        pytest.fail("freekick serve did not start:\n" + "".join(lines))
    yield f"http://127.0.0.1:{port}", proc
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()


def open_page(browser, url, size=(1280, 800), **context_args):
    context = browser.new_context(viewport={"width": size[0], "height": size[1]},
                                  **context_args)
    page = context.new_page()
    page.goto(url)
    page.wait_for_function("!document.body.innerText.includes('Connecting')", timeout=60000)
    # The panels are there and the warm-up is over ("Ready.", or a later status when an
    # earlier test has solved on the same server).
    page.wait_for_function("document.body.innerText.includes('Solve') && "
                           "!document.body.innerText.includes('Getting the solver ready')",
                           timeout=180000)
    return page


def hide_notifications(page):
    page.add_style_tag(content=".mantine-Notification-root { visibility: hidden !important; }")


def scene_is_not_blank(png: bytes) -> bool:
    """The 3D view (left of the control panel) holds a real picture."""
    from io import BytesIO

    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.float64)
    view = img[:, : int(img.shape[1] * 0.6)]
    return view.std() > 10.0 and len(np.unique(view.reshape(-1, 3), axis=0)) > 50


def choose(page, label: str, option: str) -> None:
    field = page.locator(f"label:text-is('{label}')").locator(
        "xpath=ancestor::*[contains(@class,'Flex-root')][1]").locator("input").first
    field.click()
    page.get_by_role("option", name=option).click()


def set_number(page, label: str, value: str) -> None:
    field = page.locator(f"label:text-is('{label}')").locator(
        "xpath=ancestor::*[contains(@class,'Flex-root')][1]").locator("input").first
    field.fill(value)
    field.press("Enter")


def test_solve_in_the_browser_shows_a_goal(served):
    url, proc = served
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        coach = open_page(browser, url)
        tablet = open_page(browser, url, size=(800, 600), has_touch=True)
        for page in (coach, tablet):
            hide_notifications(page)  # so that no card lies over a button
        # The paper's GA takes long enough to be caught mid-solve for the README.
        coach.get_by_text("Advanced", exact=True).click()  # open the folder
        choose(coach, "Method", "paper")
        # Long enough that the tablet's tap surely lands mid-solve; Stop ends it.
        set_number(coach, "Generations", "100000")
        time.sleep(0.5)
        coach.get_by_role("button", name="Solve").click()
        try:
            coach.wait_for_function("document.body.innerText.includes('Best so far')",
                                    timeout=60000)
        except Exception:
            coach.screenshot(path="/tmp/freekick-browser-failure.png")
            raise
        time.sleep(2.0)  # software WebGL redraws the canvas a little after the panel text
        SCREENSHOT.parent.mkdir(exist_ok=True)
        mid_solve = coach.screenshot(path=str(SCREENSHOT))  # mid-solve, for the README
        assert scene_is_not_blank(mid_solve)
        # The tablet sees the coach's solve: its Solve is disabled, its Stop is live
        # (the server also refuses a second solve itself: see test_app.py).
        tablet.wait_for_function("document.body.innerText.includes('Best so far')",
                                 timeout=30000)
        assert tablet.get_by_role("button", name="Solve").is_disabled()
        # Any screen may stop it. Two software-rendered pages and a running solve share
        # 2 cores, so the tap itself may wait a long time for the page's main thread.
        tablet.get_by_role("button", name="Stop").tap(timeout=120000)
        for page in (coach, tablet):
            page.wait_for_function("document.body.innerText.includes('Stopped')",
                                   timeout=60000)
        # Now the default method, to the end.
        choose(coach, "Method", "default")
        time.sleep(0.5)
        coach.get_by_role("button", name="Solve").click()
        for page in (coach, tablet):
            page.wait_for_function(
                "document.body.innerText.includes('Done') && "
                "document.body.innerText.includes('GOAL, ')", timeout=60000)
        text = coach.inner_text("body")
        assert "GOAL" in text and " cm" in text
        # Both screens show the same result.
        assert tablet.inner_text("body").count("GOAL") >= 1
        # The flight line reached the browser, and it ends on the target.
        last = coach.evaluate(
            "() => { const a = window.__viserSceneTree.getState()['/flight/best']"
            ".message.props.points; return Array.from(a.slice(a.length - 3)); }")
        np.testing.assert_allclose(last, [0.0, -2.9, 2.0], atol=2e-3)
        assert scene_is_not_blank(coach.screenshot())
        assert proc.poll() is None  # the server is still up
        browser.close()


def test_the_coaching_loop_in_the_browser(served, tmp_path):
    """A player, a session CSV uploaded from the device, the chance of scoring, and the
    picture of the scene downloaded as a PNG."""
    url, proc = served
    from io import BytesIO

    from PIL import Image
    from playwright.sync_api import sync_playwright

    session = Path(__file__).resolve().parent.parent / "assets" / "sessions" / "example.csv"
    bad = tmp_path / "session.csv"
    bad.write_text(session.read_text() + "kick 13,fast,20,-5,500,150\n")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = open_page(browser, url)
        hide_notifications(page)
        page.get_by_text("Ball & scenario", exact=True).click()
        choose(page, "Player", "academy")
        page.get_by_text("Measured kicks", exact=True).click()
        page.locator("input[type=file]").first.set_input_files(str(bad))
        page.wait_for_function("document.body.innerText.includes('line 14 skipped')",
                               timeout=60000)
        page.wait_for_function("document.body.innerText.includes('12 measured kicks')",
                               timeout=60000)
        page.get_by_role("button", name="Solve").click()
        page.wait_for_function("document.body.innerText.includes('P(goal)') && "
                               "document.body.innerText.includes('for academy')",
                               timeout=120000)
        assert "To his optimum (his kind of kick):" in page.inner_text("body")
        page.get_by_text("Export", exact=True).click()
        with page.expect_download(timeout=120000) as download:
            page.get_by_role("button", name="Picture (PNG)").click()
        path = tmp_path / "freekick.png"
        download.value.save_as(path)
        png = path.read_bytes()
        assert png.startswith(b"\x89PNG")
        img = Image.open(BytesIO(png))
        # The render (1280 x 720) with its caption below: the situation, the kick, P(goal).
        assert img.size[0] == 1280 and img.size[1] > 720
        caption = img.info["Description"]
        assert caption.startswith("Situation: ") and "Kick: " in caption
        assert "P(goal)" in caption and "for academy" in caption
        assert scene_is_not_blank(png)
        with page.expect_download(timeout=60000) as download:
            page.get_by_role("button", name="Session (CSV)", exact=True).click()
        rows = Path(download.value.path()).read_text().splitlines()
        assert rows[0].startswith("line,label,speed_mps") and len(rows) == 13
        SHOTS.mkdir(exist_ok=True)
        page.screenshot(path=str(SHOTS / "coaching.png"))
        assert proc.poll() is None
        browser.close()
