"""The Defend panel (issue 33) in a real browser on a tablet (1024 x 768, touch): the
coach opens Defend, picks the taker and the largest wall, taps Defend; the progress
streams, the scene's wall and keeper move to the recommended set-up and the card
says the P(goal) before and after. The search's budget is cut to a few solves
(the panel's settings_for is replaced), so the test checks the wiring, not the
search (tests/test_defend.py does that)."""

from __future__ import annotations

import os

import pytest
import viser

from physics.coaching import defend as D

pytestmark = pytest.mark.browser

from browser_kit import ARGS, CHROMIUM, SHOTS, VIEWPORTS, open_page, wait_until  # noqa: E402

if not os.path.exists(CHROMIUM):
    pytest.skip("headless Chromium is missing: install it with `apt-get install -y chromium` "
                "(Debian) to run the browser tests", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="pip install playwright (the test extra) to run these")

TINY = dict(refine=1, finalists=1, wall_steps_m=(), shade_steps_m=(0.6,), depth_steps_m=(),
            quick_evaluations=200, quick_generations=4, quick_copies=300, cross_copies=200,
            final_evaluations=300, final_generations=5)


def test_defend_on_a_tablet(monkeypatch):
    from app.gui.main import build_app
    from app.gui.panels import defend as panel

    monkeypatch.setattr(panel, "settings_for",
                        lambda search, max_wall: D.Settings(max_wall=max_wall, **TINY))
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default", solve_at_start=False)
    before = app.state.scenario
    try:
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            w, h, touch = VIEWPORTS["tablet landscape"]
            page = open_page(browser, f"http://127.0.0.1:{server.get_port()}", (w, h), touch)
            page.get_by_text("Defend", exact=True).first.tap()  # the folder opens
            page.wait_for_selector("text=Largest wall", timeout=20000)
            # The taker from the shipped profiles (and the squad's, when there is one).
            assert set(app.defend.taker.options) >= {"league", "elite", "academy", "youth"}
            app.defend.max_wall.value = "2"  # as the dropdown sets it
            button = page.get_by_role("button", name="Defend", exact=True)
            button.tap()  # (the buttons' touch size is the app's own: issue 29)
            assert wait_until(lambda: "set-ups answered" in app.defend.note.content, 120), \
                app.defend.note.content
            assert wait_until(lambda: "Before:" in app.defend.note.content
                              or "keep your set-up" in app.defend.note.content, 300), \
                app.defend.note.content
            assert wait_until(lambda: "Defend against" in app.view.panels.result.content, 60)
            after = app.state.scenario
            card = app.view.panels.result.content
            assert "%" in card and "elite" in card
            if "keep your set-up" not in card:  # the scene moved to the recommendation
                assert after is not before
                assert after.wall is None or after.wall.n_players <= 2
                assert after.keeper.offset_m is not None
            page.wait_for_function("document.body.innerText.includes('Defend against')",
                                   timeout=30000)
            page.get_by_text("His best kick against each wall size").scroll_into_view_if_needed()
            SHOTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(SHOTS / "defend_tablet.png"))
            browser.close()
    finally:
        app.stop()
        server.stop()
