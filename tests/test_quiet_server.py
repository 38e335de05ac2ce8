"""Issue 22: a server that stays quiet under abuse. A real `freekick serve`
process, started with a low file-descriptor limit, is sent what a hostile network
sends (connections that close at once, garbage, half requests, hundreds of
half-open sockets held, HEAD, OPTIONS, POST); a normal client still connects, HEAD
and OPTIONS get an HTTP answer, and its log has no traceback and at most a line
per kind per interval. The squad database lives under tmp_path."""

from __future__ import annotations

import os
import resource
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import viser
from websockets.sync.client import connect

ROOT = Path(__file__).resolve().parent.parent
PROTO = f"viser-v{viser.__version__}"
LOG_INTERVAL_S = 10.0  # app/web/quiet.py's (imported there, so this file runs on old code)
FD_LIMIT = 48  # the server starts with about 12 open: a flood of 300 runs it out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def raw(port: int, data: bytes, wait: float = 5.0) -> bytes:
    """Send data, read until the server closes (or `wait` passes)."""
    with socket.create_connection(("127.0.0.1", port), timeout=wait) as s:
        if data:
            s.sendall(data)
        out = b""
        try:
            while chunk := s.recv(65536):
                out += chunk
        except OSError:
            pass
        return out


def normal_client(port: int, timeout: float = 30.0) -> float:
    """Seconds until a screen's websocket is open and its first state arrives,
    retrying as a browser's page does."""
    t0 = time.monotonic()
    while True:
        try:
            ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTO], open_timeout=5)
            ws.recv(timeout=10)
            ws.close()
            return time.monotonic() - t0
        except Exception:  # noqa: BLE001 - a refused or reset attempt: try again
            if time.monotonic() - t0 > timeout:
                raise
            time.sleep(0.5)


def start(tmp_path: Path, port: int) -> tuple[subprocess.Popen, Path]:
    log = tmp_path / "serve.log"
    env = {**os.environ, "FREEKICK_DATA": str(tmp_path / "squad.db"), "PYTHONUNBUFFERED": "1"}
    env.pop("FREEKICK_DEBUG", None)

    def low_limit() -> None:
        resource.setrlimit(resource.RLIMIT_NOFILE, (FD_LIMIT, FD_LIMIT))

    with open(log, "w") as out:
        proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)],
                                cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                                preexec_fn=low_limit)
    t0 = time.monotonic()
    while "open http" not in log.read_text():
        assert proc.poll() is None, log.read_text()
        assert time.monotonic() - t0 < 120, "serve did not start in 120 s"
        time.sleep(0.2)
    return proc, log


def test_a_live_server_under_abuse_logs_no_traceback_and_still_lets_a_screen_in(tmp_path):
    port = free_port()
    proc, log = start(tmp_path, port)
    held: list[socket.socket] = []
    stop = threading.Event()
    try:
        head = raw(port, b"HEAD / HTTP/1.1\r\nHost: x\r\n\r\n")
        assert head.startswith(b"HTTP/1.1 200") and b"Content-Length: " in head, head[:200]
        assert head.endswith(b"\r\n\r\n"), "a HEAD answer carries no body"
        options = raw(port, b"OPTIONS / HTTP/1.1\r\nHost: x\r\n\r\n")
        assert options.startswith(b"HTTP/1.1 204") and b"Allow: GET, HEAD, OPTIONS" in options
        assert raw(port, b"POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n").startswith(
            b"HTTP/1.1 405")
        t_calm = normal_client(port)

        def abuse() -> None:
            while not stop.is_set():
                for data in (b"", b"\x00\x16\x03garbage\r\n\r\n", b"GET / HTTP/1.1\r\nHo",
                             b"GET /" + b"a" * 9000, b"HEAD / HTTP/1.1\r\n\r\n"):
                    try:
                        with socket.create_connection(("127.0.0.1", port), timeout=2) as s:
                            if data:
                                s.sendall(data)
                    except OSError:
                        pass

        for _ in range(300):  # half-open sockets, held: more than the server has descriptors
            try:
                s = socket.create_connection(("127.0.0.1", port), timeout=2)
                held.append(s)
            except OSError:
                break
        threads = [threading.Thread(target=abuse, daemon=True) for _ in range(3)]
        for t in threads:
            t.start()
        time.sleep(3.0)
        t_abused = normal_client(port)  # while the flood goes on
        stop.set()
        for t in threads:
            t.join(timeout=10)
    finally:
        stop.set()
        for s in held:
            s.close()
        time.sleep(1.0)
        proc.terminate()
        proc.wait(timeout=30)
    text = log.read_text()
    assert "Traceback" not in text, text[-3000:]
    assert len(text) < 8000, f"{len(text)} bytes of log: {text[-2000:]}"
    accept_lines = text.count("cannot accept connections")
    assert accept_lines >= 1, "the flood never ran the server out of descriptors: " + text
    assert accept_lines <= 2 + (t_abused + 6) / LOG_INTERVAL_S, text
    print(f"a screen connected in {t_calm:.2f} s calm and {t_abused:.2f} s under abuse")


def test_quiet_says_each_kind_once_per_interval_with_a_count():
    from app.web import quiet as q
    from app.web.quiet import Quiet

    assert q.LOG_INTERVAL_S == LOG_INTERVAL_S
    class Clock:
        t = 0.0

        def __call__(self):
            return self.t

    clock = Clock()
    lines: list[str] = []

    class Stream:
        def write(self, text):
            if text.strip():
                lines.append(text)

        def flush(self):
            pass

    quiet = Quiet(interval_s=10.0, clock=clock, stream=Stream())
    for i in range(1000):
        clock.t = i * 0.01  # 1000 in 10 s
        quiet.note("cannot accept", "EMFILE")
    quiet.note("other kind", "x")
    assert len(lines) == 2
    clock.t = 10.5
    quiet.note("cannot accept", "EMFILE")
    assert len(lines) == 3 and "1000 since the last such line" in lines[-1]
    assert quiet.counts["cannot accept"] == 1001
