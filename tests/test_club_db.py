"""Issue 13: the squad database (physics/club/) and its command line: save and
reload, forward migration, concurrent writes, backup, and every kind of bad file
refused in one line without being touched. Everything is written under tmp_path."""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
import stat
import threading
from pathlib import Path

import pytest

from app.cli import main
from physics.club import db as club_db
from physics.club.db import ClubError, SquadDB
from physics.coaching.session import MeasuredKick, read_csv
from physics.kick import LaunchTerms
from physics.player import load_player
from physics.scenario import load

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE_CSV = ROOT / "assets" / "sessions" / "example.csv"
ACADEMY = ROOT / "assets" / "players" / "academy.json"


@pytest.fixture(autouse=True)
def no_default_data(monkeypatch, tmp_path):
    """Never the user's own data folder, even by mistake."""
    monkeypatch.setenv("FREEKICK_DATA", str(tmp_path / "env-squad.db"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))


def kicks() -> list[MeasuredKick]:
    return read_csv(EXAMPLE_CSV.read_text()).kicks


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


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


# --------------------------------------------------------------------------- the file


def test_a_new_database_saves_and_reloads(tmp_path):
    path = tmp_path / "squad.db"
    s = load("default")
    with SquadDB(path) as db:
        db.save_player(load_player("academy").__class__(**{
            **load_player("academy").__dict__, "name": "Sam"}))
        sid = db.save_session("Sam", "example.csv", "default", s.to_json(), kicks(),
                              [(4, "bad")], 0.5)
    with SquadDB(path) as db:
        [record] = db.sessions("Sam")
        assert record.id == sid and len(record.kicks) == 12 and record.p_goal == 0.5
        assert record.kicks[0] == kicks()[0]
        assert record.bad_lines == [[4, "bad"]] and record.scenario_json == s.to_json()
        assert [p.name for p in db.players()] == ["Sam"]
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert con.execute("PRAGMA application_id").fetchone()[0] == club_db.APPLICATION_ID
    assert con.execute("SELECT MAX(version) FROM freekick_schema").fetchone()[0] == \
        club_db.SCHEMA_VERSION
    con.close()


def test_the_default_location_follows_xdg_and_the_env_var(tmp_path, monkeypatch):
    monkeypatch.delenv("FREEKICK_DATA")
    monkeypatch.setattr("builtins.__import__", _no_platformdirs(__import__))
    assert club_db.default_path() == tmp_path / "xdg" / "freekick" / "squad.db"
    db = SquadDB()  # the default folder is made on first use
    assert db.path.exists()
    db.close()
    monkeypatch.setenv("FREEKICK_DATA", str(tmp_path / "e.db"))
    assert club_db.default_path() == tmp_path / "e.db"


def _no_platformdirs(real):
    def fake(name, *args, **kwargs):
        if name == "platformdirs":
            raise ImportError(name)
        return real(name, *args, **kwargs)

    return fake


def test_an_old_schema_migrates_forward_and_keeps_its_data(tmp_path, monkeypatch):
    path = tmp_path / "squad.db"
    with SquadDB(path) as db:
        db.save_session(None, "x", "default", {}, kicks()[:2])
    later = club_db.SCHEMA_VERSION + 1
    monkeypatch.setitem(club_db.MIGRATIONS, later, "ALTER TABLE sessions ADD COLUMN notes TEXT")
    monkeypatch.setattr(club_db, "SCHEMA_VERSION", later)
    with SquadDB(path) as db:
        assert len(db.sessions(None)[0].kicks) == 2
    con = sqlite3.connect(path)
    assert [r[0] for r in con.execute("SELECT version FROM freekick_schema")] == \
        list(range(1, later + 1))
    assert "notes" in [r[1] for r in con.execute("PRAGMA table_info(sessions)")]
    con.close()


def _text_file(p: Path) -> None:
    p.write_text("these are my notes, not a database\n")


def _foreign_sqlite(p: Path) -> None:
    con = sqlite3.connect(p)
    con.execute("CREATE TABLE recipes (name TEXT)")
    con.commit()
    con.close()


def _newer(p: Path) -> None:
    SquadDB(p).close()
    con = sqlite3.connect(p)
    con.execute("INSERT INTO freekick_schema VALUES (99, 'later')")
    con.commit()
    con.close()


def _corrupt(p: Path) -> None:
    with SquadDB(p) as db:
        for i in range(40):
            db.save_session(f"p{i}", "x", "default", {"pad": "x" * 3000}, kicks())
    con = sqlite3.connect(p)
    con.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    con.close()
    data = bytearray(p.read_bytes())
    data[4096 * 3: 4096 * 6] = os.urandom(4096 * 3)  # pages of the tables, not the header
    p.write_bytes(bytes(data))


def _truncated_header(p: Path) -> None:
    p.write_bytes(b"SQLite format 3\x00" + os.urandom(200))


@pytest.mark.parametrize("make, words", [
    (_text_file, "not an SQLite file"),
    (_foreign_sqlite, "not a freekick squad database"),
    (_newer, "newer freekick (schema 99"),
    (_corrupt, "corrupt"),
    (_truncated_header, "corrupt"),
])
def test_a_bad_file_is_refused_in_one_line_and_left_alone(tmp_path, capsys, make, words):
    path = tmp_path / "bad.db"
    make(path)
    before = digest(path)
    with pytest.raises(ClubError) as err:
        SquadDB(path)
    assert str(path) in str(err.value) and words in str(err.value)
    for args in (("players", "--data", str(path)), ("history", "--player", "x", "--data",
                                                    str(path))):
        code, _, stderr = cli(capsys, *args)
        one_line(code, stderr, str(path), words)
    assert digest(path) == before


def test_a_read_only_file_or_folder_is_refused(tmp_path, capsys):
    path = tmp_path / "squad.db"
    SquadDB(path).close()
    before = digest(path)
    path.chmod(stat.S_IRUSR | stat.S_IRGRP)
    try:
        # A command that saves is refused; one that reads reads (tests/test_db_faults.py).
        code, _, err = cli(capsys, "players", "remove", "x", "--data", str(path))
        one_line(code, err, str(path), "read-only")
    finally:
        path.chmod(0o644)
    assert digest(path) == before
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        code, _, err = cli(capsys, "players", "remove", "x", "--data", str(folder / "squad.db"))
        one_line(code, err, "read-only")
    finally:
        folder.chmod(0o755)


@pytest.mark.parametrize("name, words", [
    ("{tmp}", "is a folder"),
    ("{tmp}/missing/squad.db", "does not exist"),
    ("", "not a file name"),
])
def test_bad_data_paths(tmp_path, capsys, name, words):
    code, _, err = cli(capsys, "players", "remove", "x", "--data", name.format(tmp=tmp_path))
    one_line(code, err, words)


# --------------------------------------------------------------------------- writes


def test_concurrent_writers_all_land(tmp_path):
    path = tmp_path / "squad.db"
    db = SquadDB(path)
    other = SquadDB(path)  # a second connection, as the CLI beside the app would be
    k = kicks()[0]
    errors = []

    def add(conn: SquadDB, player: str) -> None:
        session = None
        try:
            for i in range(40):
                session = conn.add_kick(session, MeasuredKick(0, f"{player} {i}", k.terms),
                                        player, "default", {})
        except Exception as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=add, args=(c, name)) for c, name in
               ((db, "a"), (db, "b"), (other, "c"), (other, "d"))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert db.count("kicks") == 160 and db.count("sessions") == 4
    assert all(len(db.sessions(n)[0].kicks) == 40 for n in "abcd")
    db.close()
    other.close()


def test_a_failed_session_leaves_nothing(tmp_path):
    with SquadDB(tmp_path / "squad.db") as db:
        bad = MeasuredKick(1, "x", LaunchTerms(float("nan"), 1, 1, 1, 1))
        good = kicks()[0]

        class Boom(Exception):
            pass

        def explode(*a):
            raise Boom

        real = db._insert_kicks
        db._insert_kicks = lambda c, sid, ks: (real(c, sid, ks[:1]), explode())
        with pytest.raises(Boom):
            db.save_session("a", "x", "default", {}, [good, bad])
        db._insert_kicks = real
        assert db.count("sessions") == 0 and db.count("kicks") == 0


def test_backup_is_a_working_copy(tmp_path, capsys):
    path = tmp_path / "squad.db"
    with SquadDB(path) as db:
        db.save_session("a", "x", "default", {}, kicks())
    out = tmp_path / "copy.db"
    code, stdout, err = cli(capsys, "backup", str(out), "--data", str(path))
    assert code == 0, err
    with SquadDB(out) as copy:
        assert len(copy.sessions("a")[0].kicks) == 12
    code, _, err = cli(capsys, "backup", str(out), "--data", str(path))
    one_line(code, err, "exists")
    code, _, err = cli(capsys, "backup", str(tmp_path / "no" / "c.db"), "--data", str(path))
    one_line(code, err, "does not exist")


# --------------------------------------------------------------------------- the CLI


def test_players_add_list_remove(tmp_path, capsys):
    data = ("--data", str(tmp_path / "squad.db"))
    profile = json.loads(ACADEMY.read_text())
    profile["name"] = "Jamie"
    f = tmp_path / "jamie.json"
    f.write_text(json.dumps(profile))
    code, out, err = cli(capsys, "players", *data)
    assert code == 0 and "no players" in out
    code, out, err = cli(capsys, "players", *data, "add", str(f))
    assert code == 0 and "Jamie" in out, err
    code, out, _ = cli(capsys, "players", "list", *data)
    assert "Jamie" in out and "0 session(s)" in out
    code, _, err = cli(capsys, "players", *data, "add", str(f))
    one_line(code, err, "already in the squad")
    code, _, err = cli(capsys, "players", *data, "add", str(ACADEMY))
    one_line(code, err, "shipped profile")
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "limits": {"max_speed_mps": -1, "spin_rpm": [0, 1]}, '
                   '"scatter": {}}')
    code, _, err = cli(capsys, "players", *data, "add", str(bad))
    one_line(code, err, "max_speed_mps")
    code, _, err = cli(capsys, "players", *data, "add", str(tmp_path / "nope.json"))
    one_line(code, err, "No such file")
    code, _, err = cli(capsys, "players", *data, "remove", "Nobody")
    one_line(code, err, "no player 'Nobody'")
    with SquadDB(tmp_path / "squad.db") as db:
        db.save_session("Jamie", "x", "default", {}, kicks())
    code, _, err = cli(capsys, "players", *data, "remove", "Jamie")
    one_line(code, err, "--with-history")
    code, out, err = cli(capsys, "players", *data, "remove", "Jamie", "--with-history")
    assert code == 0 and "1 session" in out, err
    with SquadDB(tmp_path / "squad.db") as db:
        assert db.count("players") == 0 and db.count("kicks") == 0


def test_session_save_and_history(tmp_path, capsys):
    data = ("--data", str(tmp_path / "squad.db"))
    for _ in range(2):
        code, out, err = cli(capsys, "session", str(EXAMPLE_CSV), "--player", "academy",
                             "--save", *data)
        assert code == 0, err
        assert "saved        session" in out
    code, out, err = cli(capsys, "history", "--player", "academy", *data)
    assert code == 0 and "2 session(s)" in out and "P(goal)" in out, err
    code, out, err = cli(capsys, "history", "--player", "academy", "--json", *data)
    doc = json.loads(out)
    assert [len(s["kicks"]) for s in doc["sessions"]] == [12, 12]
    assert doc["sessions"][0]["p_goal"] is not None
    assert doc["sessions"][0]["speed_sd_kmh"] > 0
    code, _, err = cli(capsys, "history", "--player", "acadamy", *data)
    one_line(code, err, "no player 'acadamy'")
    code, _, err = cli(capsys, "session", str(EXAMPLE_CSV), "--save", *data)
    one_line(code, err, "--save needs --player")


def test_serve_refuses_a_bad_database_before_serving(tmp_path, capsys):
    import socket

    bad = tmp_path / "notes.db"
    _text_file(bad)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, _, err = cli(capsys, "serve", "--port", str(port), "--data", str(bad))
    one_line(code, err, str(bad), "not an SQLite file")


# Made by the release before issue 21 (main at b02a469, schema 1): the squad player Sam
# with the example session (12 kicks) and Mencke et al.'s two kicks, whose observed
# crossing and landing that schema dropped.
SCHEMA_1_DB = ROOT / "tests" / "data" / "squad_schema1.db"
OBSERVED_CSV = (
    "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,contact_left_cm,"
    "contact_up_cm,cross_y_m,cross_z_m,land_x_m,land_y_m,flight_time_s\n"
    "crossing,27.1,16.3,-6.4,620,150,,,-2.412,1.873,,,0.912\n"
    "landing,15.0,42.8,0,0,0,,,,,-1.422,0.3,\n"
    "by contact,25.4,14.2,-2.1,,,-2.5,1.0,,,,,\n")


def test_a_saved_session_keeps_every_column_of_its_kicks(tmp_path):
    session = read_csv(OBSERVED_CSV)
    assert not session.errors
    assert session.kicks[0].observed.flight_time_s == 0.912
    assert session.kicks[2].contact_cm == (-2.5, 1.0)
    with SquadDB(tmp_path / "squad.db") as db:
        sid = db.save_session(None, "seen.csv", "default", {}, session.kicks)
        one = db.add_kick(None, session.kicks[0])
    with SquadDB(tmp_path / "squad.db", mode="read") as db:
        assert db.session_kicks(sid) == session.kicks
        assert db.session_kicks(one) == session.kicks[:1]
        assert [r.kicks for r in db.sessions(None)] == [session.kicks, session.kicks[:1]]


def test_a_database_of_the_last_release_migrates_forward(tmp_path):
    path = tmp_path / "squad.db"
    path.write_bytes(SCHEMA_1_DB.read_bytes())
    before = digest(path)
    # Read-only (history, players list): not migrated, not changed, and still read.
    with SquadDB(path, mode="read") as db:
        old = db.sessions("Sam")
        assert [len(r.kicks) for r in old] == [12, 2]
        assert all(k.observed is None and k.contact_cm is None for r in old for k in r.kicks)
    assert digest(path) == before
    with SquadDB(path) as db:  # written to: migrated forward in one transaction
        assert db.sessions("Sam") == old
        assert [p.name for p in db.players()] == ["Sam"]
        mencke = read_csv((ROOT / "assets" / "validation" / "mencke2020_session.csv")
                          .read_text())
        sid = db.save_session("Sam", "again.csv", "default", {}, mencke.kicks)
    con = sqlite3.connect(path)
    assert [r[0] for r in con.execute("SELECT version FROM freekick_schema")] == [1, 2]
    con.close()
    with SquadDB(path, mode="read") as db:
        again = db.session_kicks(sid)
        assert again == mencke.kicks and again[0].observed.cross_yz_m == (1.61, 0.203)
        assert [r.kicks for r in db.sessions("Sam")[:2]] == [r.kicks for r in old]
