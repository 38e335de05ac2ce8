"""Issue 30: every new door bounded. An output never replaces a device, a pipe or a
socket (calibrate, atlas, session exports, backup); every read of a file a person
names is bounded, special files included (/dev/zero, a pipe); the squad database
notices its file replaced under it and loses nothing. Everything is written under
tmp_path; a device is made there with mknod (as root; elsewhere those cases skip)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physics import files
from physics.files import FileRefused, output_problem, read_limited, write_atomic


def run(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=Path(__file__).resolve().parent.parent)


def a_device(where: Path) -> Path:
    """A character device like /dev/null (1, 3) under tmp_path, or skip (not root)."""
    try:
        os.mknod(where, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("mknod needs root")
    return where


def specials(tmp_path: Path) -> dict[str, Path]:
    """A FIFO, a socket and (as root) a device, each under tmp_path."""
    import socket

    out = {"fifo": tmp_path / "fifo"}
    os.mkfifo(out["fifo"])
    sock = tmp_path / "sock"
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(sock))
    s.close()
    out["socket"] = sock
    with_dev = tmp_path / "dev"
    try:
        os.mknod(with_dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        out["device"] = with_dev
    except PermissionError:
        pass
    return out


def kinds(paths: dict[str, Path]) -> dict[str, int]:
    return {k: stat.S_IFMT(os.lstat(p).st_mode) for k, p in paths.items()}


FIXTURE = [HealthCheck.function_scoped_fixture]
SHOTS = "id,lateral_m,distance_m,outcome\n" + "".join(
    f"{i},{y},{x},{'Goal' if i % 2 else 'Saved'}\n"
    for i, (y, x) in enumerate([(0, 20), (4, 22), (-6, 24), (8, 26), (0, 28)] * 6))


# ------------------------------------------------------------------ outputs (item 1)

def test_output_problem_names_what_a_special_file_is(tmp_path):
    paths = specials(tmp_path)
    words = {"fifo": "a pipe", "socket": "a socket", "device": "a device"}
    for key, path in paths.items():
        assert words[key] in output_problem(path)
    assert "a folder" in output_problem(tmp_path)
    assert output_problem(tmp_path / "new.json") is None
    assert "no such folder" in output_problem(tmp_path / "no" / "x.json")
    assert "null byte" in output_problem(tmp_path / "a\0b.json")  # a problem, not a crash
    with pytest.raises(FileRefused, match="null byte"):
        read_limited(tmp_path / "a\0b.csv", 10)
    long = tmp_path / ("p" * 250 + ".json")  # near the 255-byte limit: the temporary fits
    write_atomic(long, "{}")
    assert long.read_text() == "{}"
    link = tmp_path / "link"
    link.symlink_to(paths["fifo"])
    assert "a pipe" in output_problem(link)  # what a link points at is what is written


def test_write_atomic_never_replaces_a_special_file(tmp_path):
    paths = specials(tmp_path)
    before = kinds(paths)
    for path in paths.values():
        with pytest.raises(FileRefused):
            write_atomic(path, "{}")
    assert kinds(paths) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths.values())


@settings(max_examples=30, deadline=None, suppress_health_check=FIXTURE)
@given(first=st.binary(max_size=3000), second=st.binary(max_size=3000),
       mode=st.sampled_from([0o600, 0o640, 0o644]))
def test_write_atomic_replaces_a_regular_file_whole_and_keeps_its_mode(tmp_path, first,
                                                                      second, mode):
    folder = tmp_path / f"w{abs(hash((first, second, mode)))}"
    folder.mkdir()
    path = folder / "out.json"
    write_atomic(path, first)
    os.chmod(path, mode)
    write_atomic(path, second)
    assert path.read_bytes() == second
    assert stat.S_IMODE(path.stat().st_mode) == mode
    assert [p.name for p in folder.iterdir()] == ["out.json"]  # no temporary file left
    link = folder / "link.json"
    link.symlink_to(path)
    write_atomic(link, first)  # written through: the link stays a link
    assert link.is_symlink() and path.read_bytes() == first


def test_calibrate_refuses_a_device_or_a_pipe_before_the_fit(tmp_path):
    shots = tmp_path / "shots.csv"
    shots.write_text(SHOTS, encoding="utf-8")
    paths = specials(tmp_path)
    before = kinds(paths)
    for path in paths.values():
        out = run("calibrate", "--shots", str(shots), "--out", str(path), "--copies", "50")
        assert out.returncode == 2, out.stderr
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and "not a regular file" in lines[0], out.stderr
        assert "scale" not in out.stderr  # refused before any of the fit ran
    assert kinds(paths) == before


def test_session_exports_refuse_a_pipe_or_a_device(tmp_path):
    session = tmp_path / "s.csv"
    session.write_text("speed_kmh,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg\n"
                       "100,15,0,500,90\n", encoding="utf-8")
    paths = specials(tmp_path)
    before = kinds(paths)
    for flag in ("--export-csv", "--export-json", "--calibrate"):
        for path in paths.values():
            out = run("session", str(session), flag, str(path))
            assert out.returncode == 2 and "not a regular file" in out.stderr, out.stderr
            assert len(out.stderr.strip().splitlines()) == 1
    assert kinds(paths) == before


def test_backup_never_replaces_or_writes_into_what_is_there(tmp_path):
    from physics.club.db import ClubError, SquadDB

    db = SquadDB(tmp_path / "squad.db", create_folder=False)
    paths = specials(tmp_path)
    before = kinds(paths)
    for path in paths.values():
        with pytest.raises(ClubError, match="exists"):
            db.backup(path)
    assert kinds(paths) == before
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere.db")
    with pytest.raises(ClubError, match="exists"):
        db.backup(link)
    assert not (tmp_path / "nowhere.db").exists()
    db.backup(tmp_path / "copy.db")
    assert (tmp_path / "copy.db").read_bytes()[:16] == b"SQLite format 3\x00"
    db.close()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


def test_an_atlas_folder_holding_a_pipe_is_refused_in_one_line(tmp_path):
    from physics.coaching import atlas

    settings_ = atlas.Settings("academy", "elite", "default", (20.0, 22.0, -1.0, 1.0), 1.0, 0)
    for name in ("spots.jsonl", "atlas.png"):
        folder = tmp_path / name.replace(".", "_")
        folder.mkdir()
        os.mkfifo(folder / name)
        with pytest.raises(atlas.AtlasError, match=f"its {name} is a pipe"):
            atlas.Store(folder, settings_)
        assert stat.S_ISFIFO(os.lstat(folder / name).st_mode)
        assert sorted(p.name for p in folder.iterdir()) == [name]  # settings.json not made


# ------------------------------------------------------------------ bounded reads (item 6)

@settings(max_examples=40, deadline=None, suppress_health_check=FIXTURE)
@given(size=st.integers(0, 5000), limit=st.integers(0, 5000))
def test_read_limited_returns_the_file_or_refuses_past_the_limit(tmp_path, size, limit):
    path = tmp_path / "f.bin"
    data = bytes(i % 251 for i in range(size))
    path.write_bytes(data)
    if size <= limit:
        assert read_limited(path, limit) == data
    else:
        with pytest.raises(FileRefused, match=f"more than {limit:,} bytes"):
            read_limited(path, limit)


def test_read_limited_bounds_devices_and_pipes(tmp_path, monkeypatch):
    with pytest.raises(FileRefused, match="a device"):
        read_limited(Path("/dev/zero"), 1_000_000)
    assert read_limited(Path("/dev/null"), 10) == b""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    monkeypatch.setattr(files, "PIPE_IDLE_S", 0.3)
    with pytest.raises(FileRefused, match="sent nothing"):  # no writer: no hang
        read_limited(fifo, 100)

    def writer(n: int) -> None:
        try:
            with open(fifo, "wb") as f:
                f.write(b"a" * n)
        except BrokenPipeError:  # the reader stopped at its limit, as it should
            pass

    monkeypatch.setattr(files, "PIPE_IDLE_S", 10.0)
    for n, ok in ((500, True), (3_000_000, False)):
        t = threading.Thread(target=writer, args=(n,))
        t.start()
        if ok:
            assert read_limited(fifo, 1000) == b"a" * n
        else:
            with pytest.raises(FileRefused, match="more than 1,000,000 bytes"):
                read_limited(fifo, 1_000_000)
        t.join(30)
        assert not t.is_alive()


@pytest.mark.parametrize("command", ["predict", "calibrate"])
def test_predict_and_calibrate_refuse_dev_zero_in_one_line(tmp_path, command):
    extra = ["--out", str(tmp_path / "p.json")] if command == "calibrate" else []
    out = run(command, "--shots", "/dev/zero", *extra, timeout=120)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "more than 20,000,000 bytes" in lines[0], out.stderr
    assert not (tmp_path / "p.json").exists()


def test_predict_reads_a_pipe(tmp_path):
    fifo = tmp_path / "shots"
    os.mkfifo(fifo)

    def writer() -> None:
        with open(fifo, "w", encoding="utf-8") as f:
            f.write(SHOTS)

    t = threading.Thread(target=writer)
    t.start()
    out = run("predict", "--shots", str(fifo), "--json", timeout=300)
    t.join(30)
    assert out.returncode == 0, out.stderr
    assert '"id": "29"' in out.stdout


# ------------------------------------------------------------------ the database's file (item 2)

def _kick():
    from physics.coaching.session import MeasuredKick
    from physics.kick import LaunchTerms

    return MeasuredKick(0, "by hand", LaunchTerms(25.0, 15.0, 0.0, 500.0, 90.0))


def _kicks_on_disk(path: Path) -> int:
    import sqlite3

    con = sqlite3.connect(path.resolve().as_uri() + "?mode=ro", uri=True)
    try:
        return con.execute("SELECT COUNT(*) FROM kicks").fetchone()[0]
    finally:
        con.close()


@pytest.mark.parametrize("how", ["replaced", "deleted"])
def test_a_change_is_not_written_into_a_replaced_or_deleted_file(tmp_path, how):
    from physics.club.db import ClubError, SquadDB
    from physics.club.faults import REPLACED

    path = tmp_path / "squad.db"
    db = SquadDB(path, create_folder=False)
    db.add_kick(None, _kick())
    db.backup(tmp_path / "backup.db")
    db.add_kick(None, _kick())
    if how == "replaced":
        os.replace(tmp_path / "backup.db", path)  # a backup restored over it
        before = path.read_bytes()
    else:
        path.unlink()
    assert db.replaced
    with pytest.raises(ClubError) as caught:
        db.add_kick(None, _kick())
    assert caught.value.kind == REPLACED
    assert caught.value.reason == "the squad file was replaced on disk; reopen it"
    if how == "replaced":
        assert path.read_bytes() == before and _kicks_on_disk(path) == 1
    else:
        assert not path.exists()
    db.reopen()  # the file now at the path: the restored one, or a new squad
    assert not db.replaced
    db.add_kick(None, _kick())
    db.close()
    assert _kicks_on_disk(path) == (2 if how == "replaced" else 1)


@pytest.mark.parametrize("how", ["replaced", "deleted"])
def test_no_kick_is_lost_when_the_squad_file_is_replaced_under_the_app(tmp_path, how):
    """The issue's case: the app runs, a backup is restored over its file (or the
    file is deleted), seven kicks are entered. Each screen line says the file was
    replaced; nothing goes into the orphan; Save again opens the file now on disk
    and saves all seven there, and a restart finds them."""
    import viser

    from app.gui.main import build_app
    from physics.club.db import SquadDB

    path = tmp_path / "squad.db"
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    db = SquadDB(path, create_folder=False)
    app = build_app(server, "default", squad=db)
    said: list[str] = []
    app.squad.notify_client = lambda client, title, body: said.append(f"{title}: {body}")

    class Event:
        client = None
        client_id = None

    try:
        app.coaching.add_measured(_kick().terms, None)
        db.backup(tmp_path / "backup.db")
        assert _kicks_on_disk(path) == 1 and not said
        if how == "replaced":
            os.replace(tmp_path / "backup.db", path)
        else:
            path.unlink()
        for _ in range(7):
            app.coaching.add_measured(_kick().terms, None)
        assert len(app.state.measured) == 8 and len(said) == 7, said
        assert all(s.startswith("Not saved: The squad file was replaced on disk; reopen it")
                   and "kept on screen" in s for s in said), said
        assert "7 change(s) not saved yet" in app.squad.unsaved_note.content
        assert "Save again* opens the file now on disk" in app.squad.unsaved_note.content
        if how == "replaced":
            assert _kicks_on_disk(path) == 1  # the restored file, untouched
        else:
            assert not path.exists()
        app.squad.on_save_again(Event())
        assert said[-1].startswith("Saved"), said
        assert app.squad.unsaved_note.content == ""
        app.coaching.add_measured(_kick().terms, None)  # and the next kick lands too
    finally:
        app.stop()
        server.stop()
        db.close()
    restarted = SquadDB(path, mode="read")
    want = (1 if how == "replaced" else 0) + 7 + 1
    assert sum(len(r.kicks) for r in restarted.sessions()) == want
    restarted.close()


def test_atlas_out_refuses_a_device_and_a_folder_holding_a_pipe_in_one_line(tmp_path, capsys):
    from app.cli import main

    cli = ["atlas", "--player", "academy", "--region", "20,22,-1,1", "--spacing", "1",
           "--workers", "0", "--out"]
    folder = tmp_path / "atlas"
    folder.mkdir()
    os.mkfifo(folder / "spots.jsonl")
    for out, words in ((folder, "its spots.jsonl is a pipe"), ("/dev/null", "/dev/null")):
        code = main([*cli, str(out)])
        err = capsys.readouterr().err
        assert code == 2 and words in err and err.count("\n") == 1, err
        assert "--out" in err  # the flag named, as the atlas's errors are
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert sorted(p.name for p in folder.iterdir()) == ["spots.jsonl"]


def test_a_replaced_file_that_is_no_squad_database_is_not_opened_and_nothing_is_lost(tmp_path):
    from physics.club.db import ClubError, SquadDB
    from physics.club.faults import REPLACED

    path = tmp_path / "squad.db"
    db = SquadDB(path, create_folder=False)
    db.add_kick(None, _kick())
    db.backup(tmp_path / "good.db")
    (tmp_path / "notes.txt").write_text("not a database\n")
    os.replace(tmp_path / "notes.txt", path)
    with pytest.raises(ClubError) as caught:
        db.add_kick(None, _kick())
    assert caught.value.kind == REPLACED
    with pytest.raises(ClubError, match="not an SQLite file"):
        db.reopen()
    assert path.read_text() == "not a database\n"  # left as it is
    with pytest.raises(ClubError) as again:  # still refused, still kept by the caller
        db.add_kick(None, _kick())
    assert again.value.kind == REPLACED and db.replaced
    os.replace(tmp_path / "good.db", path)
    db.reopen()
    db.add_kick(None, _kick())
    db.close()
    assert _kicks_on_disk(path) == 2
