"""The README's picture of the keeper: the app in-process, a jumping wall and an
elite keeper set through the Keeper & wall panel, Solve pressed in headless
Chromium, the replay paused with the keeper mid-dive, and the page captured.

    python benchmarks/screenshot_keeper.py                  # docs/keeper_screenshot.png
    python benchmarks/screenshot_keeper.py --out /tmp/k.png --views   # also other cameras

Needs Debian's chromium (`apt-get install -y chromium`) and Playwright (the test extra).
"""

from __future__ import annotations

import argparse
import socket
import sys
import time
from pathlib import Path

import numpy as np
import viser

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from app.gui.main import build_app  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
SIZE = (1280, 800)
# Cameras (position, look-at) in the goal's frame: x out of the goal, y along the
# line (+ the kicker's right), z up. The first is the README's.
VIEWS = {
    "front": ((6.5, 1.5, 2.0), (0.0, 1.1, 1.1)),
    "closeup": ((4.0, 0.5, 1.8), (0.5, -1.5, 1.4)),
    "over_the_wall": ((21.0, 2.5, 3.2), (0.0, -1.0, 1.2)),
}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout: float, what: str) -> None:
    t0 = time.perf_counter()
    while not predicate():
        if time.perf_counter() - t0 > timeout:
            raise SystemExit(f"timed out waiting for {what}")
        time.sleep(0.02)


def mid_dive_s(flight, depth_m: float) -> float:
    """When the ball is half a metre short of the keeper's plane: he is well into his
    dive, and the ball near his gloves."""
    x = flight.positions_m[:, 0]
    i = int(np.argmax(x < depth_m + 0.5))
    return float(flight.times_s[i])


def set_camera(server: viser.ViserServer, position, look_at) -> None:
    for client in server.get_clients().values():
        client.camera.position = position
        client.camera.look_at = look_at
        client.camera.up_direction = (0.0, 0.0, 1.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "keeper_screenshot.png")
    ap.add_argument("--views", action="store_true", help="also save the other cameras")
    args = ap.parse_args()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    port = free_port()
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    app = build_app(server, "default")
    try:
        k = app.keeper.c  # as a coach sets them
        k.keeper_on.value = True
        k.profile.value = "elite"
        k.usual.value = True
        k.players.value = "4"
        k.jump.value = 40.0
        wait_for(lambda: app.state.scenario.keeper is not None
                 and app.state.scenario.wall.jump_m == 0.4, 10, "the keeper and the wall")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_context(viewport={"width": SIZE[0], "height": SIZE[1]}).new_page()
            page.goto(f"http://127.0.0.1:{port}")
            page.wait_for_function("!document.body.innerText.includes('Connecting')",
                                   timeout=60000)
            page.add_style_tag(content=".mantine-Notification-root "
                                       "{ visibility: hidden !important; }")
            page.get_by_role("button", name="Solve").click()
            # (the default method can be done before a poll would see it running)
            wait_for(lambda: not app.state.solving and app.state.best is not None, 120,
                     "the solve")
            flight = app.state.display
            # The panels a coach would look at: the result and the keeper's.
            for folder in ("Target & wall", "Keeper & wall"):
                page.get_by_text(folder, exact=True).click()
            page.get_by_text("The shown kick").scroll_into_view_if_needed()
            app.controls.c.play.value = True  # pause the replay...
            wait_for(lambda: app.animator.opponents is not None
                     and app.animator.opponents.flight is flight, 10, "the animator")
            t = mid_dive_s(flight, app.state.scenario.keeper.depth_m)
            app.animator.clock = t  # ...with the keeper mid-dive
            print(f"{flight.outcome}, flight {flight.t_s:.2f} s, shown at t = {t:.2f} s; "
                  f"{k.shot.content}")
            views = VIEWS if args.views else dict(list(VIEWS.items())[:1])
            for i, (name, (position, look_at)) in enumerate(views.items()):
                set_camera(server, position, look_at)
                time.sleep(2.0)  # software WebGL: let a few frames render
                out = args.out if i == 0 else args.out.with_name(f"{args.out.stem}_{name}.png")
                page.screenshot(path=str(out))
                print("wrote", out)
            browser.close()
    finally:
        app.stop()
        server.stop()


if __name__ == "__main__":
    main()
