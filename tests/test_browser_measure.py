"""Measured kicks > From video on a tablet (issue 23): a synthetic clip uploaded
from the device, its first frame shown, the goal's corners and the ball entered,
the kick measured on the worker, and the measured kick joining the session with
its uncertainty in words."""

from __future__ import annotations

import numpy as np
import pytest
import viser

from physics.kick import LaunchTerms, from_launch_terms
from physics.measure.camera import goal_corners_m
from physics.measure.render import ClipSpec, render_clip, tripod_camera
from tests.browser_kit import ARGS, CHROMIUM, open_page, wait_until

pytestmark = pytest.mark.browser
sync_api = pytest.importorskip("playwright.sync_api")


def field(page, label: str):
    return page.locator(f"label:text-is('{label}')").locator(
        "xpath=ancestor::*[contains(@class,'Flex-root')][1]").locator(
        "input:not([type=hidden]), textarea").first


def test_a_clip_from_the_tablet_becomes_a_measured_kick(tmp_path):
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    try:
        scenario = app.state.scenario
        terms = LaunchTerms(27.0, 14.0, -3.0, 500.0, 60.0)
        kick = from_launch_terms(terms, scenario.ball_position_m, scenario.target_m)
        camera = tripod_camera(scenario, 0.0, 960, 540, 60.0)
        clip = tmp_path / "kick.mp4"
        render_clip(scenario, kick, camera, ClipSpec(fps=60.0, strike_s=0.1, duration_s=1.2),
                    clip)
        uv, _ = camera.project(np.vstack([goal_corners_m(7.32, 2.44),
                                          np.array(scenario.ball_position_m)[None, :]]))
        corners = ";".join(f"{u:.1f},{v:.1f}" for u, v in uv[:4])
        ball = f"{uv[4, 0]:.1f},{uv[4, 1]:.1f}"
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = open_page(browser, f"http://127.0.0.1:{server.get_port()}", (1024, 768),
                             touch=True)
            page.locator(":text-is('Measured kicks'):visible").first.tap(timeout=60000)
            page.locator(":text-is('From video'):visible").first.tap(timeout=60000)
            page.locator("input[type=file][accept='video/*']").set_input_files(str(clip))
            page.wait_for_function("document.body.innerText.includes('960 x 540 px, 60 fps')",
                                   timeout=120000)
            assert app.coaching.video.image.visible  # the first frame, with its grid
            for label, text in (("Goal corners (px)", corners), ("Ball at rest (px)", ball)):
                box = field(page, label)
                box.fill(text)
                box.press("Enter")
            assert wait_until(lambda: app.coaching.video.corners.value == corners
                              and app.coaching.video.ball.value == ball, 20)
            page.get_by_role("button", name="Measure kick").tap(timeout=60000)
            page.wait_for_function("document.body.innerText.includes('give or take')",
                                   timeout=180000)
            text = page.inner_text("body")
            assert "video 1" in text and "km/h, give or take" in text
            assert wait_until(lambda: any(k.label == "video 1" for k in app.state.measured), 30)
            got = next(k for k in app.state.measured if k.label == "video 1").terms
            assert abs(got.speed_mps - terms.speed_mps) < 0.05 * terms.speed_mps
            assert abs(got.launch_deg - terms.launch_deg) < 1.5
            # Flown and drawn with the session, as a launch monitor's kicks are.
            assert wait_until(lambda: any(f.kick.label == "video 1"
                                          for f in (app.state.flown or [])), 60)
            browser.close()
    finally:
        app.stop()
        server.stop()
