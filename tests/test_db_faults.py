"""Issue 22: the squad database when the machine fails under it. A full disk, a
read-only file, folder and disk, a lock held by another program, a kill during a
write, a torn WAL, refused files with a WAL of their own and 0-byte files: each
says what is wrong in one line, and each test asserts what is on disk afterwards
(read through a connection of its own), not only the message. Everything is
written under tmp_path; the tmpfs cases mount one there (as root), the others use
SQLite's page limit and file modes."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import sqlite3
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from disks import KICKS, PLAYERS, SESSIONS, FullDisk, mount_tmpfs, remount_read_only, unmount

from app.cli import main
from physics.club import db as club_db
from physics.club.db import ClubError, SquadDB
from physics.coaching.session import MeasuredKick, read_csv
from physics.kick import LaunchTerms

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE_CSV = ROOT / "assets" / "sessions" / "example.csv"
KICK = MeasuredKick(0, "by hand", LaunchTerms(25.0, 15.0, 0.0, 500.0, 90.0))


@pytest.fixture(autouse=True)
def no_default_data(monkeypatch, tmp_path):
    monkeypatch.setenv("FREEKICK_DATA", str(tmp_path / "env-squad.db"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))


@pytest.fixture
def tmpfs(tmp_path):
    where = tmp_path / "disk"
    if not mount_tmpfs(where):
        pytest.skip("cannot mount a tmpfs here (needs root); the page-limit cases still run")
    yield where
    unmount(where)


@pytest.fixture(params=["tmpfs", "page-limit"])
def disk(request, tmp_path):
    if request.param == "tmpfs":
        folder = request.getfixturevalue("tmpfs")
    else:
        folder = tmp_path / "plain"
        folder.mkdir()
    return FullDisk(request.param, folder)


def kicks() -> list[MeasuredKick]:
    return read_csv(EXAMPLE_CSV.read_text()).kicks


def digest(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.exists() else None


def on_disk(path: Path, sql: str = KICKS) -> int:
    """What the file holds, through a read-only connection of the test's own."""
    con = sqlite3.connect(path.resolve().as_uri() + "?mode=ro", uri=True)
    try:
        return con.execute(sql).fetchone()[0]
    finally:
        con.close()


def cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line(code: int, err: str, *words: str) -> None:
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, err


# --------------------------------------------------------------------------- a full disk


def test_a_full_disk_says_so_and_keeps_every_committed_kick(disk):
    path = disk.folder / "live.db"
    db = SquadDB(path)
    try:
        session = db.add_kick(None, KICK, "Sam", "default", {"pad": "x" * 1000})
        disk.fill(db._conn)
        for _ in range(6):
            with pytest.raises(ClubError) as err:
                db.add_kick(session, KICK, "Sam")
            assert err.value.kind == "full", err.value
            assert "the disk is full" in str(err.value) and str(path) in str(err.value)
            assert "rollback" not in str(err.value)  # the real error, not ROLLBACK's
        assert on_disk(path) == 1  # the kick committed before is there, nothing half
        disk.free()
        db.add_kick(session, KICK, "Sam")  # the same connection works again
        assert on_disk(path) == 2
        assert on_disk(path, SESSIONS) == 1
    finally:
        db.close()
    assert on_disk(path, "PRAGMA quick_check") == "ok"


def test_a_cli_save_on_a_full_disk_is_one_line_and_leaves_the_file(tmpfs, tmp_path, capsys):
    path = tmpfs / "squad.db"
    SquadDB(path).close()
    profile = tmp_path / "jamie.json"
    profile.write_text((ROOT / "assets" / "players" / "academy.json").read_text()
                       .replace('"academy"', '"Jamie"'))
    full = FullDisk("tmpfs", tmpfs)
    full.fill()
    before = digest(path)
    code, _, err = cli(capsys, "players", "add", str(profile), "--data", str(path))
    one_line(code, err, str(path), "the disk is full")
    assert digest(path) == before
    full.free()  # a reader needs room for its -shm
    assert on_disk(path, PLAYERS) == 0


# --------------------------------------------------------------------------- read-only


def _squad_with_sessions(path: Path, n: int = 2) -> None:
    with SquadDB(path) as db:
        for _ in range(n):
            db.save_session("academy", "example.csv", "default", {}, kicks(), (), 0.4)


def test_a_read_only_file_can_be_read_and_is_left_as_it_is(tmp_path, capsys):
    path = tmp_path / "backup.db"
    _squad_with_sessions(path)
    path.chmod(stat.S_IRUSR | stat.S_IRGRP)
    before = digest(path)
    listing = sorted(os.listdir(tmp_path))
    try:
        code, out, err = cli(capsys, "history", "--player", "academy", "--data", str(path))
        assert code == 0 and "2 session(s)" in out, err
        code, out, err = cli(capsys, "players", "--data", str(path))
        assert code == 0, err
        code, _, err = cli(capsys, "players", "remove", "x", "--data", str(path))
        one_line(code, err, str(path), "read-only")
        with SquadDB(path, mode="auto") as db:  # the app's way: shown, not written
            assert db.read_only and len(db.sessions("academy")) == 2
            with pytest.raises(ClubError) as e:
                db.add_kick(None, KICK, "academy")
            assert e.value.kind == "read-only"
    finally:
        path.chmod(0o644)
    assert digest(path) == before
    assert sorted(os.listdir(tmp_path)) == listing  # no -wal, no -shm left behind


def test_a_read_only_disk_can_be_read_wal_and_all(tmpfs, capsys):
    """A backup on a read-only disk, one with a -wal not yet checkpointed: read
    whole, and nothing on the disk changes (the disk could not change anyway, but
    the old code refused it)."""
    path = tmpfs / "squad.db"
    db = SquadDB(path)
    for _ in range(3):
        db.save_session("academy", "example.csv", "default", {}, kicks(), (), 0.4)
    wal = path.with_name("squad.db-wal")
    shutil.copyfile(path, tmpfs / "copy.db")  # the files as a live app leaves them
    shutil.copyfile(wal, tmpfs / "copy.db-wal")
    db.close()
    for extra in ("squad.db-wal", "squad.db-shm"):
        (tmpfs / extra).unlink(missing_ok=True)
    remount_read_only(tmpfs)
    for name, sessions in (("squad.db", 3), ("copy.db", 3)):
        target = tmpfs / name
        before = (digest(target), digest(target.with_name(name + "-wal")))
        code, out, err = cli(capsys, "history", "--player", "academy", "--data", str(target))
        assert code == 0 and f"{sessions} session(s)" in out, (name, err)
        assert (digest(target), digest(target.with_name(name + "-wal"))) == before
    code, _, err = cli(capsys, "players", "remove", "x", "--data", str(path))
    one_line(code, err, "read-only")


def test_the_squad_panel_shows_a_read_only_database_and_says_a_kick_is_not_saved(tmp_path):
    import viser

    from app.gui.main import build_app

    path = tmp_path / "backup.db"
    _squad_with_sessions(path)
    path.chmod(stat.S_IRUSR)
    before = digest(path)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    db = SquadDB(path, mode="auto")
    app = build_app(server, "default", squad=db)
    said = []
    app.squad.notify_client = lambda client, title, body: said.append(f"{title}: {body}")
    try:
        app.squad.picker.value = "academy"
        assert "2 saved sessions" in app.squad.listing.content
        assert "read-only" in app.squad.unsaved_note.content
        app.coaching.add_measured(KICK.terms, None)
        assert len(app.state.measured) == 1  # on screen
        assert said and "read-only" in said[-1] and "on screen" in said[-1], said
    finally:
        app.stop()
        server.stop()
        db.close()
        path.chmod(0o644)
    assert digest(path) == before


# --------------------------------------------------------------------------- the app


def test_the_app_keeps_unsaved_kicks_and_saves_them_when_there_is_room(disk):
    """The issue's case: one kick, the disk fills, six more. Each of the six says
    "Not saved: the disk is full; the kick is kept on screen"; the file holds only
    what was saved; with room again the next kick saves every waiting one."""
    import viser

    from app.gui.main import build_app

    path = disk.folder / "live.db"
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    db = SquadDB(path)
    app = build_app(server, "default", squad=db)
    said: list[str] = []
    app.squad.notify_client = lambda client, title, body: said.append(f"{title}: {body}")
    try:
        app.coaching.add_measured(KICK.terms, None)
        assert on_disk(path) == 1 and not said
        disk.fill(db._conn)
        for _ in range(6):
            app.coaching.add_measured(KICK.terms, None)
        assert len(app.state.measured) == 7
        assert len(said) == 6, said
        assert all(s.startswith("Not saved: The disk is full; the kick is kept on screen")
                   for s in said), said
        assert on_disk(path) == 1  # nothing lost silently: the screen said so six times
        assert "6 change(s) not saved yet" in app.squad.unsaved_note.content
        disk.free()
        app.coaching.add_measured(KICK.terms, None)
        assert said[-1].startswith("Saved"), said
        assert on_disk(path) == 8 and on_disk(path, SESSIONS) == 1
        assert app.squad.unsaved_note.content == ""
    finally:
        app.stop()
        server.stop()
        db.close()


def test_a_locked_database_keeps_the_kick_and_save_again_lands_it(tmp_path, monkeypatch):
    import viser

    from app.gui.main import build_app

    monkeypatch.setattr(club_db, "BUSY_TIMEOUT_S", 0.3)
    path = tmp_path / "squad.db"
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    db = SquadDB(path)
    app = build_app(server, "default", squad=db)
    said: list[str] = []
    app.squad.notify_client = lambda client, title, body: said.append(f"{title}: {body}")
    other = sqlite3.connect(path, isolation_level=None)
    try:
        other.execute("BEGIN EXCLUSIVE")  # another program holds the file
        app.coaching.add_measured(KICK.terms, None)
        assert said and said[-1].startswith("Not saved: Another program holds the database"), \
            said
        assert "kept on screen" in said[-1]
        other.execute("ROLLBACK")
        assert on_disk(path) == 0

        class Event:
            client = None
            client_id = None

        app.squad.on_save_again(Event())
        assert said[-1].startswith("Saved"), said
        assert on_disk(path) == 1
    finally:
        other.close()
        app.stop()
        server.stop()
        db.close()


# --------------------------------------------------------------------------- refused files


def _foreign_with_wal(p: Path) -> None:
    con = sqlite3.connect(p)
    con.execute("PRAGMA journal_mode=WAL")
    con.execute("CREATE TABLE recipes (name TEXT)")
    con.commit()
    con.execute("PRAGMA wal_autocheckpoint=0")
    con.executemany("INSERT INTO recipes VALUES (?)", [("x" * 300,)] * 40)
    con.commit()
    _copy_live(p, con)


def _newer_with_wal(p: Path) -> None:
    SquadDB(p).close()
    con = sqlite3.connect(p)
    con.execute("PRAGMA wal_autocheckpoint=0")
    con.execute("INSERT INTO freekick_schema VALUES (99, 'later')")
    con.commit()
    _copy_live(p, con)


def _copy_live(p: Path, con: sqlite3.Connection) -> None:
    """p and its -wal as a live program leaves them (the WAL not yet checkpointed):
    copied while the connection is open, which would checkpoint them on close."""
    tmp = p.with_name("live-" + p.name)
    shutil.copyfile(p, tmp)
    shutil.copyfile(p.with_name(p.name + "-wal"), tmp.with_name(tmp.name + "-wal"))
    con.close()
    for suffix in ("", "-wal", "-shm"):
        p.with_name(p.name + suffix).unlink(missing_ok=True)
    tmp.rename(p)
    tmp.with_name(tmp.name + "-wal").rename(p.with_name(p.name + "-wal"))


@pytest.mark.parametrize("make, words", [
    (_foreign_with_wal, "not a freekick squad database"),
    (_newer_with_wal, "newer freekick (schema 99"),
])
def test_a_refused_file_and_its_wal_are_left_byte_for_byte(tmp_path, capsys, make, words):
    path = tmp_path / "other.db"
    make(path)
    wal = path.with_name("other.db-wal")
    assert wal.stat().st_size > 0
    before = (digest(path), digest(wal))
    with pytest.raises(ClubError) as err:
        SquadDB(path)
    assert words in str(err.value)
    for args in (("players", "--data", str(path)),
                 ("players", "add", str(EXAMPLE_CSV), "--data", str(path)),
                 ("history", "--player", "x", "--data", str(path))):
        code, _, stderr = cli(capsys, *args)
        one_line(code, stderr, str(path), words)
    assert (digest(path), digest(wal)) == before


def test_a_zero_byte_file_is_new_only_for_a_command_that_saves(tmp_path, capsys):
    path = tmp_path / "squad.db"
    path.touch()
    code, _, err = cli(capsys, "history", "--player", "academy", "--data", str(path))
    one_line(code, err, str(path), "empty file (0 bytes)")
    code, _, err = cli(capsys, "players", "--data", str(path))
    one_line(code, err, "empty file (0 bytes)")
    assert path.stat().st_size == 0 and sorted(os.listdir(tmp_path)) == ["squad.db"]
    profile = tmp_path / "jamie.json"
    profile.write_text((ROOT / "assets" / "players" / "academy.json").read_text()
                       .replace('"academy"', '"Jamie"'))
    code, out, err = cli(capsys, "players", "add", str(profile), "--data", str(path))
    assert code == 0, err
    assert "was an empty file (0 bytes): set up as a new squad database" in err
    assert on_disk(path, PLAYERS) == 1


def test_a_missing_file_is_read_as_an_empty_squad_and_not_made(tmp_path, capsys):
    path = tmp_path / "squad.db"
    code, out, err = cli(capsys, "players", "--data", str(path))
    assert code == 0 and "no players" in out, err
    assert not path.exists()


# --------------------------------------------------------------------------- kills, torn WAL


WRITER = """
import sys
from physics.club.db import SquadDB
from physics.coaching.session import read_csv
kicks = read_csv(open(sys.argv[2]).read()).kicks
db = SquadDB(sys.argv[1])
print("ready", flush=True)
while True:
    db.save_session("academy", "example.csv", "default", {"pad": "x" * 4000}, kicks)
"""


def test_a_kill_during_writes_leaves_only_whole_sessions(tmp_path):
    path = tmp_path / "squad.db"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(path), str(EXAMPLE_CSV)],
                            cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(1.5)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    with SquadDB(path) as db:
        sessions = db.sessions("academy")
    assert sessions, "the writer saved nothing in 1.5 s"
    assert all(len(s.kicks) == 12 for s in sessions)  # no half session
    assert on_disk(path) == 12 * len(sessions)
    assert on_disk(path, "PRAGMA quick_check") == "ok"


def test_a_torn_wal_keeps_the_sessions_before_the_tear(tmp_path):
    path = tmp_path / "live.db"
    db = SquadDB(path)
    db._conn.execute("PRAGMA wal_autocheckpoint=0")
    for _ in range(6):
        db.save_session("academy", "example.csv", "default", {"pad": "x" * 3000}, kicks())
    torn = tmp_path / "torn.db"
    shutil.copyfile(path, torn)
    wal = (tmp_path / "live.db-wal").read_bytes()
    db.close()
    # A power cut mid-COMMIT: the last frame is half written.
    (tmp_path / "torn.db-wal").write_bytes(wal[:len(wal) - 2000])
    with SquadDB(torn) as again:
        sessions = again.sessions("academy")
        assert 1 <= len(sessions) <= 5, len(sessions)  # the torn commit is not there
        assert all(len(s.kicks) == 12 for s in sessions)
        again.add_kick(sessions[0].id, KICK)  # and the file takes new writes
    assert on_disk(torn) == 12 * len(sessions) + 1
    assert on_disk(torn, "PRAGMA quick_check") == "ok"
