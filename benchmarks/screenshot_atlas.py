"""The README's picture of the Atlas layer: the app in-process, the academy player's
atlas computed through the Atlas panel (3 m spots, across the goal), seen from above;
then a spot tapped and the view from behind its ball (saved beside it as *_tap.png).
Needs Debian's chromium and Playwright (the test extra).

    python benchmarks/screenshot_atlas.py [--out docs/atlas_screenshot.png]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))

import viser  # noqa: E402
from screenshot_keeper import ARGS, CHROMIUM, free_port, set_camera, wait_for  # noqa: E402

from app.gui.main import build_app  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "atlas_screenshot.png")
    out = ap.parse_args().out
    from playwright.sync_api import sync_playwright

    port = free_port()
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    app = build_app(server, "default")
    try:
        app.worker.ready.wait(120)
        app.controls.c.player.value = "academy"
        wait_for(lambda: app.state.player is not None, 10, "the player")
        app.atlas_panel.start((17.0, 35.0, -20.0, 20.0), 3.0)
        wait_for(lambda: not app.state.atlas.todo
                 and len(app.state.atlas.rows) == app.state.atlas.total, 600, "the atlas")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_context(viewport={"width": 1280, "height": 800}).new_page()
            page.goto(f"http://127.0.0.1:{port}")
            page.wait_for_function("!document.body.innerText.includes('Connecting')",
                                   timeout=60000)
            page.add_style_tag(content=".mantine-Notification-root "
                                       "{ visibility: hidden !important; }")
            page.get_by_text("Atlas", exact=True).click()
            set_camera(server, (26.0, 0.01, 42.0), (20.0, 0.0, 0.0))
            time.sleep(3.0)  # software WebGL: let a few frames render
            page.screenshot(path=str(out))
            print("wrote", out)
            app.atlas_panel.on_tap(SimpleNamespace(ray_origin=(26.0, -9.0, 30.0),
                                                   ray_direction=(0.0, 0.0, -1.0),
                                                   client_id=None))
            wait_for(lambda: app.state.best is not None, 60, "the spot's kick")
            s = app.state.scenario
            bx, by, _ = s.ball_position_m
            set_camera(server, (bx + 6.0, by - 3.0, 3.0), (0.0, 0.0, 1.0))
            time.sleep(3.0)
            tap = out.with_name(out.stem + "_tap.png")
            page.screenshot(path=str(tap))
            print("wrote", tap, "-", app.panels.status.content)
            browser.close()
    finally:
        app.stop()
        server.stop()


if __name__ == "__main__":
    main()
