"""Issue 29's done-when, end to end: `freekick serve` on a fresh install (an empty numba
cache, an empty cache of opening kicks) in a subprocess, headless Chromium at a
laptop's size. The page shows the solved kick in km/h, its P(goal) for the league taker
and the Solve button while the solver is still getting ready (the kernels compile in
a child process); a Solve pressed then is queued, said so, and runs. Ctrl-C with the
page still open, and the restart on the same port comes up at once (the closed
connections' TIME_WAIT refused it for about a minute) and the page reconnects."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

from browser_kit import ARGS, CHROMIUM, TMP_SHOTS  # noqa: E402

if not os.path.exists(CHROMIUM):
    pytest.skip("headless Chromium is missing: install it with `apt-get install -y chromium` "
                "(Debian) to run the browser tests", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="pip install playwright (the test extra) to run these")

ROOT = Path(__file__).resolve().parent.parent
TEXT = "document.body.innerText.includes({!r})"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve(port: int, env: dict) -> tuple[subprocess.Popen, list[str]]:
    """`freekick serve` until it prints its address (or exits: its lines are kept)."""
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    while True:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            return proc, lines
        lines.append(line)
        if "freekick: open http://" in line:
            return proc, lines


def stop(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGINT)  # Ctrl-C
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def test_a_fresh_install_opens_on_a_kick_queues_solve_and_restarts_on_its_port():
    fresh = tempfile.mkdtemp(prefix="freekick-first-start-")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(NUMBA_CACHE_DIR=os.path.join(fresh, "numba"),
               FREEKICK_CACHE=os.path.join(fresh, "cache"),
               FREEKICK_DATA=os.path.join(fresh, "squad.db"))
    port = free_port()
    proc, lines = serve(port, env)
    assert proc.poll() is None, "".join(lines)
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_context(viewport={"width": 1280, "height": 800}).new_page()
        try:
            page.goto(f"http://127.0.0.1:{port}")
            page.wait_for_function(f"{TEXT.format('km/h')} && {TEXT.format('P(goal)')}",
                                   timeout=60000)
            body = page.inner_text("body")
            # Drawn while the kernels still compile (a cold compile takes 30-100 s here).
            assert "Getting the solver ready" in body, body[:2000]
            assert "for a league taker (no player picked)" in body
            solve = page.get_by_role("button", name="Solve")
            assert solve.is_visible() and solve.is_enabled()
            page.add_style_tag(content=".mantine-Notification-root { visibility: hidden; }")
            page.screenshot(path=str(TMP_SHOTS / "first_start.png"))
            solve.click()
            page.wait_for_function(TEXT.format("Solve is queued"), timeout=30000)
            page.wait_for_function(TEXT.format("Done: the kick"), timeout=600000)
            # Ctrl-C with the page open, and at once the same port again.
            stop(proc)
            proc, lines = serve(port, env)
            out = "".join(lines)
            assert proc.poll() is None and "taken" not in out, out
            assert f"open http://localhost:{port}" in out
            # The page reconnects to the new server: the kick is there again.
            page.wait_for_function(f"{TEXT.format('km/h')} && "
                                   f"!{TEXT.format('Connecting')}", timeout=120000)
        finally:
            browser.close()
            stop(proc)
    # The solve of the opening situation was cached for the next start.
    assert len(list(Path(fresh, "cache").glob("opening-*.json"))) == 1
