"""Issue 13: the access code, with real HTTP and websocket clients on 127.0.0.1
against a server bound with the code on: no code, a wrong code, the right code
(in the query, then the cookie it leaves), and the back-off; and `freekick serve
--host 0.0.0.0` making a code and printing the join address that carries it."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.cli import main
from app.cli.common import UsageError
from app.cli.serve import check_code
from app.web.access import AccessCode, new_code, qr_svg
from app.web.origin import viser_server

ROOT = Path(__file__).resolve().parent.parent
PROTO = f"viser-v{viser.__version__}"


class Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def get(port: int, path: str = "/", cookie: str | None = None) -> tuple[int, str, str | None]:
    """(status, body's start, Set-Cookie) of a GET."""
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}",
                                 headers={"Cookie": cookie} if cookie else {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read(200).decode("utf-8", "replace"), r.headers.get("Set-Cookie")
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read().decode(), None


def websocket(port: int, path: str = "", cookie: str | None = None) -> int:
    """101 when the handshake is taken (and the state arrives), else the status."""
    try:
        ws = connect(f"ws://127.0.0.1:{port}{path}", subprotocols=[PROTO], open_timeout=10,
                     additional_headers={"Cookie": cookie} if cookie else {})
    except InvalidStatus as exc:
        return exc.response.status_code
    ws.recv(timeout=10)
    ws.close()
    return 101


@pytest.fixture
def coded():
    clock = Clock()
    access = AccessCode("s3cret-code", max_wrong=3, wait_s=30.0, clock=clock)
    server, _ = viser_server("127.0.0.1", 0, access=access, verbose=False)
    yield server.get_port(), access, clock
    server.stop()


def test_no_code_and_a_wrong_code_are_refused_with_a_line_saying_how_to_join(coded):
    port, access, _ = coded
    for path in ("/", "/index.html", "/?code=", "/?code=s3cret-cod"):
        status, body, cookie = get(port, path)
        assert status == 403 and cookie is None
        assert "join address" in body and body.count("\n") == 1
        assert "s3cret" not in body
    assert websocket(port) == 403
    assert websocket(port, "/?code=nope") == 403  # the second wrong code ("/?code=" is none)
    assert websocket(port, "/?code=nope2") == 403  # the third: from now on, it waits
    assert websocket(port, "/?code=s3cret-code") == 429
    assert access.refused == 8


def test_the_right_code_serves_the_page_and_its_websocket(coded):
    port, access, _ = coded
    status, body, cookie = get(port, "/?code=s3cret-code")
    assert status == 200 and "<html" in body.lower()
    assert cookie.startswith(access.cookie_name + "=s3cret-code") and "HttpOnly" in cookie
    jar = cookie.split(";")[0]
    assert get(port, "/", jar)[0] == 200  # the browser's next requests
    assert websocket(port, cookie=jar) == 101  # the page's own websocket
    assert websocket(port, "/?code=s3cret-code") == 101  # a program with the code
    assert websocket(port) == 403
    # A cookie of an earlier run (another code) is no code at all, not a wrong one.
    assert get(port, "/", f"freekick_{port}_0123456789ab=old")[0] == 403
    assert access.verdict("127.0.0.1", None) == 403
    assert access._wrong == {}


def test_a_handful_of_wrong_codes_makes_the_address_wait(coded):
    port, access, clock = coded
    for _ in range(3):
        assert get(port, "/?code=guess")[0] == 403
    status, body, _ = get(port, "/?code=s3cret-code")
    assert status == 429 and "wait 30 s" in body  # even the right code waits
    assert websocket(port, "/?code=s3cret-code") == 429
    assert access.verdict("192.0.2.7", "s3cret-code") == 200  # another address is not held
    clock.t += 31
    assert get(port, "/?code=s3cret-code")[0] == 200
    # The right code clears the count: two more mistakes do not lock it out.
    for _ in range(2):
        assert get(port, "/?code=guess")[0] == 403
    assert get(port, "/?code=s3cret-code")[0] == 200


def test_codes_are_checked_and_made_well():
    assert check_code("abcd-1234_.~") == "abcd-1234_.~"
    for bad in ("abc", "a b c d", "x" * 129, "caf\u00e9code", "a/b?c=d"):
        with pytest.raises(UsageError):
            check_code(bad)
    codes = {new_code() for _ in range(50)}
    assert len(codes) == 50 and all(len(c) >= 16 for c in codes)
    svg = qr_svg("http://192.0.2.1:8080/?code=abc")
    assert svg.startswith("<svg") and "path" in svg


def test_a_bad_access_code_flag_is_one_line(capsys):
    assert main(["serve", "--access-code", "a b", "--port", "1"]) == 2
    err = capsys.readouterr().err
    assert "--access-code" in err and len(err.strip().splitlines()) == 1


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_serve_on_every_interface_needs_the_printed_code(tmp_path):
    port = free_port()
    env = {**os.environ, "FREEKICK_DATA": str(tmp_path / "squad.db"), "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "0.0.0.0",
                             "--port", str(port)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        join = None
        t0 = time.monotonic()
        while join is None and time.monotonic() - t0 < 90:
            line = proc.stdout.readline()
            assert line, "serve ended before printing its address"
            m = re.search(r"open (http://\S+/\?code=(\S+))", line)
            if m:
                join, code = m.group(1), m.group(2)
        assert join is not None and str(port) in join and len(code) >= 16
        assert get(port, "/")[0] == 403
        assert websocket(port) == 403
        status, _, cookie = get(port, f"/?code={code}")
        assert status == 200
        assert websocket(port, cookie=cookie.split(";")[0]) == 101
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        proc.stdout.close()


@pytest.mark.browser
def test_a_browser_joins_with_the_code_and_not_without(tmp_path):
    """viser's page opens its websocket on the page's own address: the cookie left
    by /?code= must carry it (checked in headless Chromium)."""
    if not os.path.exists("/usr/bin/chromium"):
        pytest.skip("headless Chromium is missing (apt-get install -y chromium)")
    sync_api = pytest.importorskip("playwright.sync_api")
    port = free_port()
    env = {**os.environ, "FREEKICK_DATA": str(tmp_path / "squad.db")}
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port),
                             "--access-code", "tablet-code-42"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        while "open http://" not in (line := proc.stdout.readline()):
            assert line, "serve ended before printing its address"
        assert "/?code=tablet-code-42" in line
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=[
                "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run"])
            page = browser.new_page()
            response = page.goto(f"http://127.0.0.1:{port}/")
            assert response.status == 403 and "access code" in page.inner_text("body")
            page.goto(f"http://127.0.0.1:{port}/?code=tablet-code-42")
            page.get_by_role("button", name="Solve").wait_for(timeout=60_000)
            page.wait_for_function("!document.body.innerText.includes('Connecting')",
                                   timeout=60_000)
            # The cookie alone, as a tablet reopening the bare address: page and websocket.
            page.goto(f"http://127.0.0.1:{port}/")
            page.get_by_role("button", name="Solve").wait_for(timeout=60_000)
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        proc.stdout.close()


# --------------------------------------------------------------------------- issue 22


def test_many_addresses_meet_a_global_ceiling_on_wrong_codes(coded):
    """A client with many addresses is not slowed by the per-address back-off; the
    server-wide ceiling stops it: past it no code is looked at, the right one too."""
    port, access, clock = coded
    access.max_wrong_global = 10
    for i in range(10):  # one wrong code each from ten addresses: none is held
        assert access.verdict(f"192.0.2.{i}", "guess") == 403
    assert access.verdict("198.51.100.1", "another-guess") == 429
    assert access.verdict("198.51.100.2", "s3cret-code") == 429  # not looked at
    status, body, _ = get(port, "/?code=s3cret-code")
    assert status == 429 and "on this server in the last minute" in body
    assert get(port, "/")[0] == 403  # no code: nothing guessed, the usual answer
    clock.t += 61
    assert get(port, "/?code=s3cret-code")[0] == 200


def test_the_code_comes_from_a_file_or_the_environment(tmp_path, monkeypatch):
    from app.cli.serve import code_from
    from app.web.access import ENV_VAR

    f = tmp_path / "code"
    f.write_text("from-a-file-123\n")
    env = {ENV_VAR: " from-the-env-456\n"}
    assert code_from(None, str(f), env) == "from-a-file-123"
    assert code_from(None, None, env) == "from-the-env-456"
    assert code_from("given-789", None, env) == "given-789"  # the flag, then file, then env
    assert code_from(None, None, {}) is None
    for make, words in ((lambda p: p.write_text(""), "is empty"),
                        (lambda p: p.write_text("x" * 5000), "over 4096 bytes"),
                        (lambda p: p.write_text("two words\n"), "4-128 letters"),
                        (lambda p: p.mkdir(), "is a folder"),
                        (lambda p: os.mkfifo(p), "not a regular file"),
                        (lambda p: None, "cannot be read")):
        bad = tmp_path / f"bad{len(words)}"
        make(bad)
        with pytest.raises(UsageError, match=words) as err:
            code_from(None, str(bad), {})
        assert "--access-code-file" in str(err.value)
    with pytest.raises(UsageError, match=f"\\${ENV_VAR} must be 4-128"):
        code_from(None, None, {ENV_VAR: "a b"})


def _serve_with(tmp_path, args, env_extra) -> tuple[subprocess.Popen, int]:
    port = free_port()
    env = {**os.environ, "FREEKICK_DATA": str(tmp_path / "squad.db"), "PYTHONUNBUFFERED": "1",
           **env_extra}
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port),
                             *args], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 90:
        line = proc.stdout.readline()
        assert line, "serve ended before printing its address"
        if "open http" in line:
            return proc, port
    raise AssertionError("serve did not start")


@pytest.mark.parametrize("how", ["file", "env"])
def test_serve_takes_the_code_from_a_file_or_the_environment_not_the_command_line(
        tmp_path, how):
    from app.web.access import ENV_VAR

    code = "kept-out-of-ps-" + how
    f = tmp_path / "code.txt"
    f.write_text(code + "\n")
    args, env = (["--access-code-file", str(f)], {}) if how == "file" else ([], {ENV_VAR: code})
    proc, port = _serve_with(tmp_path, args, env)
    try:
        cmdline = Path(f"/proc/{proc.pid}/cmdline").read_bytes().decode()
        assert code not in cmdline
        assert get(port, "/")[0] == 403
        assert get(port, f"/?code={code}")[0] == 200
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        proc.stdout.close()
