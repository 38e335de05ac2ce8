"""Issue 13 in the app: what the coach puts in is saved as it is accepted and is
there after a restart (the Squad panel lists it and plots the progress); two
screens adding kicks at once both land; a solved kick is saved; and a real
server process killed (SIGKILL) mid-upload loses nothing committed before and
leaves no half session. Every database lives under tmp_path."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

import msgspec
import pytest
import viser
import zstandard
from viser import _messages
from viser_clients import wait_for as shared_wait_for
from websockets.sync.client import connect

from app.gui.main import build_app
from physics.club.db import SquadDB

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE_CSV = ROOT / "assets" / "sessions" / "example.csv"
PROTO = f"viser-v{viser.__version__}"
CAMERA = _messages.ViewerCameraMessage((1, 0, 0, 0), (30, 0, 3), 1.0, 0.01, 1000.0, 480, 640,
                                       (0, 0, 1), (0, 0, 1))


@pytest.fixture(autouse=True)
def no_default_data(monkeypatch, tmp_path):
    monkeypatch.setenv("FREEKICK_DATA", str(tmp_path / "env-squad.db"))


class Event:
    client = None
    client_id = None


def wait_for(predicate, timeout=30.0, what="condition"):
    """tests/viser_clients.py's wait_for with this file's timeout and poll step."""
    shared_wait_for(predicate, timeout, what, step=0.05)


def start(path: Path, join_url: str | None = None):
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    db = SquadDB(path)
    return server, db, build_app(server, "default", squad=db, join_url=join_url)


def stop(server, db, app) -> None:
    app.stop()
    server.stop()
    db.close()


def test_sessions_and_a_calibration_survive_a_restart(tmp_path):
    path = tmp_path / "squad.db"
    server, db, app = start(path)
    try:
        app.controls.c.player.value = "academy"
        wait_for(lambda: app.state.player is not None, what="the player")
        app.coaching.import_csv("monday.csv", EXAMPLE_CSV.read_bytes())
        app.coaching.on_add(Event())
        app.coaching.on_add(Event())
        app.coaching.on_calibrate(Event())
        calibrated = app.state.player.name
        assert "calibrated" in calibrated
    finally:
        stop(server, db, app)
    server, db, app = start(path)  # the app restarted between two uploads
    try:
        assert calibrated in app.controls.players  # the club's profile is in the picker
        assert calibrated in app.squad.picker.options
        app.controls.c.player.value = "academy"
        wait_for(lambda: app.state.player is not None and app.state.player.name == "academy")
        app.coaching.import_csv("thursday.csv", EXAMPLE_CSV.read_bytes())
        assert app.squad.picker.value == "academy"
        listing = app.squad.listing.content
        assert "3 saved sessions" in listing, listing
        assert "monday.csv" in listing and "thursday.csv" in listing
        assert "entered by hand, 2 kicks" in listing and "P(goal)" in listing
        assert app.squad.plot.content.startswith('<img alt="progress"')
        assert len(app.squad.plot.content) > 5000  # a real picture
    finally:
        stop(server, db, app)
    with SquadDB(path) as db:
        assert [len(r.kicks) for r in db.sessions("academy")] == [12, 2, 12]
        assert db.player(calibrated) is not None


class Screen:
    """A websocket client speaking viser's protocol, as a tablet's page does."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTO], max_size=None)
        self.messages: list[dict] = []
        self.stop = threading.Event()
        self.send(CAMERA)
        threading.Thread(target=self.drain, daemon=True).start()

    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def drain(self) -> None:
        while not self.stop.is_set():
            try:
                raw = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return
            try:  # viser 1.1.1's frame: two sizes, then zstd-compressed msgpack
                size = int.from_bytes(raw[8:16], "little")
                inner = zstandard.ZstdDecompressor().decompress(
                    raw[16:16 + size], max_output_size=int.from_bytes(raw[:8], "little"))
                self.messages.extend(msgspec.msgpack.decode(inner)["messages"])
            except (msgspec.DecodeError, zstandard.ZstdError, KeyError, TypeError):
                pass

    def find(self, type_name: str, label: str) -> str | None:
        for m in list(self.messages):
            if isinstance(m, dict) and m.get("type") == type_name and \
                    m.get("props", {}).get("label") == label:
                return m["uuid"]
        return None

    def close(self) -> None:
        self.stop.set()
        self.ws.close()


def test_two_screens_adding_kicks_at_once_both_land_and_a_solve_is_saved(tmp_path):
    server, db, app = start(tmp_path / "squad.db", join_url="http://192.0.2.1:8080/?code=abcd")
    screens = []
    try:
        assert "<svg" in app.squad.qr.content  # the join address as a QR code
        port = server.get_port()
        screens = [Screen(port), Screen(port)]
        wait_for(lambda: len(server.get_clients()) == 2, what="two screens")
        button = app.coaching.c.add._impl.uuid
        go = threading.Barrier(2)

        def press(screen: Screen) -> None:
            go.wait()
            for _ in range(8):  # within a screen's burst of clicks
                screen.send(_messages.GuiUpdateMessage(button, {"value": True}))

        threads = [threading.Thread(target=press, args=(s,)) for s in screens]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wait_for(lambda: db.count("kicks") == 16, what="16 kicks saved")
        assert len(app.state.measured) == 16
        assert db.count("sessions") == 1  # one sitting entered by hand
        with app.state.lock:
            app.state.generations = 30
        assert app.worker.request_solve()
        wait_for(lambda: db.count("solves") == 1, timeout=120, what="the solve saved")
        [solve] = db.solves(None)
        assert solve["report"]["kick"] and solve["scenario"] == "default"
    finally:
        for s in screens:
            s.close()
        stop(server, db, app)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session_csv(n: int, speed: float) -> bytes:
    rows = ["label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg"]
    rows += [f"k{i},{speed + (i % 7) * 0.1:.2f},14,{(i % 5) * 0.2:.1f},480,85" for i in range(n)]
    return ("\n".join(rows) + "\n").encode()


def upload(screen: Screen, button: str, name: str, content: bytes, parts: int = 4,
           send_parts: int | None = None) -> None:
    transfer = uuid.uuid4().hex
    screen.send(_messages.FileTransferStartUpload(button, transfer, name, "text/csv", parts,
                                                  len(content)))
    size = -(-len(content) // parts)
    for i in range(parts if send_parts is None else send_parts):
        screen.send(_messages.FileTransferPart(button, transfer, i,
                                               content[i * size:(i + 1) * size]))


def test_sigkill_mid_upload_loses_nothing_committed_and_leaves_no_half_session(tmp_path):
    path = tmp_path / "squad.db"
    port = free_port()
    env = {**os.environ, "FREEKICK_DATA": str(path), "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    screen = None
    try:
        while "open http://" not in (line := proc.stdout.readline()):
            assert line, "serve ended before printing its address"
        screen = Screen(port)
        wait_for(lambda: screen.find("GuiUploadButtonMessage", "Import session (CSV)"),
                 what="the upload button")
        button = screen.find("GuiUploadButtonMessage", "Import session (CSV)")

        def sessions() -> list[tuple]:
            con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10)
            try:
                return con.execute("SELECT s.source, COUNT(k.id) FROM sessions s LEFT JOIN "
                                   "kicks k ON k.session_id=s.id GROUP BY s.id ORDER BY s.id"
                                   ).fetchall()
            finally:
                con.close()

        upload(screen, button, "first.csv", session_csv(1000, 24.0))
        wait_for(lambda: path.exists() and sessions() == [("first.csv", 1000)],
                 what="the first session committed")
        upload(screen, button, "torn.csv", session_csv(1000, 25.0), send_parts=2)  # half sent
        upload(screen, button, "last.csv", session_csv(1000, 26.0))  # sent whole, then...
        time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)  # ...killed as it is read, flown or written
        proc.wait(timeout=30)
    finally:
        if screen is not None:
            screen.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    rows = con.execute("SELECT s.source, COUNT(k.id) FROM sessions s LEFT JOIN kicks k ON "
                       "k.session_id=s.id GROUP BY s.id ORDER BY s.id").fetchall()
    con.close()
    print("sessions after the kill:", rows)
    assert rows[0] == ("first.csv", 1000)  # committed before: still there
    assert all(n == 1000 for _, n in rows)  # no half session
    assert "torn.csv" not in [source for source, _ in rows]
    with SquadDB(path) as db:  # and the app's own reader takes it
        assert len(db.sessions(None)[0].kicks) == 1000
