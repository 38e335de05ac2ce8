"""Measured kicks > From video on an upright tablet (issues 23 and 31): a synthetic
clip uploaded from the device, its first frame shown in the scene, the goal's four
corners and the ball tapped on it with a finger (768 x 1024, touch), the kick
measured on the worker, and the measured kick joining the session with its
uncertainty in words."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
import viser

from app.gui.frame_taps import BOARD_CENTRE_M, BOARD_ROTATION, BOARD_WIDTH_M
from physics.kick import LaunchTerms, from_launch_terms
from physics.measure.camera import goal_corners_m
from physics.measure.render import ClipSpec, render_clip, tripod_camera
from tests.browser_kit import ARGS, CHROMIUM, SHOTS, new_client, open_page, project, wait_until

pytestmark = pytest.mark.browser
sync_api = pytest.importorskip("playwright.sync_api")
WIDTH, HEIGHT = 960, 540
CANVAS_JS = """() => { const r = document.querySelector('canvas').getBoundingClientRect();
  return [r.left, r.top, r.width, r.height]; }"""


def board_point(u: float, v: float) -> np.ndarray:
    """Where the clip's pixel (u, v) stands in the world, on the board."""
    h_m = BOARD_WIDTH_M * HEIGHT / WIDTH
    local = np.array([(u / WIDTH - 0.5) * BOARD_WIDTH_M, (0.5 - v / HEIGHT) * h_m, 0.0])
    return BOARD_CENTRE_M + BOARD_ROTATION @ local


def test_a_clip_tapped_on_the_tablet_becomes_a_measured_kick(tmp_path):
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default")
    video = app.coaching.video
    try:
        scenario = app.state.scenario
        terms = LaunchTerms(27.0, 14.0, -3.0, 500.0, 60.0)
        kick = from_launch_terms(terms, scenario.ball_position_m, scenario.target_m)
        camera = tripod_camera(scenario, 0.0, WIDTH, HEIGHT, 60.0)
        clip = tmp_path / "kick.mp4"
        render_clip(scenario, kick, camera, ClipSpec(fps=60.0, strike_s=0.1, duration_s=1.2),
                    clip)
        truth, _ = camera.project(np.vstack([goal_corners_m(7.32, 2.44),
                                             np.array(scenario.ball_position_m)[None, :]]))
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            known = set(server.get_clients())
            page = open_page(browser, f"http://127.0.0.1:{server.get_port()}", (768, 1024),
                             touch=True)
            client = new_client(server, known)
            page.locator(":text-is('Measured kicks'):visible").first.tap(timeout=60000)
            page.locator(":text-is('From video'):visible").first.tap(timeout=60000)
            page.locator("input[type=file][accept='video/*']").set_input_files(str(clip))
            page.wait_for_function("document.body.innerText.includes('960 x 540 px, 60 fps')",
                                   timeout=120000)
            page.get_by_role("button", name="Tap the frame").tap(timeout=60000)
            assert wait_until(lambda: float(np.linalg.norm(
                np.asarray(client.camera.look_at) - BOARD_CENTRE_M)) < 1.0, 60)
            time.sleep(1.0)  # the board's image decoded and drawn
            for i, (u, v) in enumerate(truth):
                # The finger lands where the client's own camera shows the pixel; a tap
                # the page missed (still drawing) is tapped again.
                for _ in range(4):
                    sx, sy, _ = project(client, board_point(u, v)[None, :])[0]
                    left, top, w, h = page.evaluate(CANVAS_JS)
                    page.touchscreen.tap(left + sx * w, top + sy * h)
                    if wait_until(lambda i=i: len(video.board.snapshot()) > i, 5):
                        break
                got = video.board.snapshot()
                assert len(got) == i + 1
                # A finger's tap lands on a screen pixel: within a clip pixel or so of the
                # point aimed at (the board is shown at about half the clip's size).
                assert np.hypot(got[i][0] - u, got[i][1] - v) < 2.5
            page.wait_for_function("document.body.innerText.includes('All five tapped')",
                                   timeout=30000)
            # Each tap marked on the board, the typed fields filled from them.
            assert len(video.corners.value.split(";")) == 4 and video.ball.value
            if os.environ.get("FREEKICK_SCREENSHOTS"):
                SHOTS.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(SHOTS / "measure_taps.png"))
            # Undo takes the ball's tap back; tapped again, it is in.
            page.get_by_role("button", name="Undo tap").tap(timeout=60000)
            assert wait_until(lambda: len(video.board.snapshot()) == 4 and not video.ball.value)
            for _ in range(4):
                sx, sy, _ = project(client, board_point(*truth[4])[None, :])[0]
                left, top, w, h = page.evaluate(CANVAS_JS)
                page.touchscreen.tap(left + sx * w, top + sy * h)
                if wait_until(lambda: len(video.board.snapshot()) == 5, 5):
                    break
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
            # Back to the pitch: the camera where it was before the taps.
            page.get_by_role("button", name="Back to the pitch").tap(timeout=60000)
            assert wait_until(lambda: float(np.linalg.norm(
                np.asarray(client.camera.look_at) - BOARD_CENTRE_M)) > 100.0, 30)
            browser.close()
    finally:
        app.stop()
        server.stop()
