"""The squad database: one SQLite file (WAL mode) holding the club's players,
their sessions of measured kicks and the kicks solved for them.

Every accepted change is one transaction (BEGIN IMMEDIATE ... COMMIT), so a server
killed mid-upload leaves the file as it was before that upload. One connection is
shared by the app's callback threads behind a lock; other processes (the CLI while
the app runs) wait on SQLite's own lock for up to BUSY_TIMEOUT_S.

A file that is not ours, is corrupt, is from a newer schema or cannot be written
is refused with a ClubError naming the file and the problem. It is looked at through
a read-only connection first (no checkpoint), so a refused file and its -wal are
left byte for byte as they were; "read" mode (`history`, `players list`) changes
nothing on disk at all. A change that cannot be saved (a full disk, a read-only
file, a lock held too long, a corrupt page) raises a ClubError whose `kind` says
which (physics/club/faults.py); nothing of that change is in the file.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import sqlite3
import stat
import tempfile
import threading
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from physics.club import ENV_VAR, faults
from physics.club.faults import ClubError
from physics.club.migrations import APPLICATION_ID, MIGRATIONS, SCHEMA_VERSION
from physics.coaching.session import OBSERVED_COLUMNS, MeasuredKick, Observed
from physics.kick import LaunchTerms
from physics.player import PlayerError, PlayerProfile, from_dict

SQLITE_MAGIC = b"SQLite format 3\x00"
BUSY_TIMEOUT_S = 10.0


def default_path() -> Path:
    """$FREEKICK_DATA, else the user's data folder: platformdirs when installed,
    else the XDG rule ($XDG_DATA_HOME or ~/.local/share)/freekick/squad.db."""
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env)
    try:
        import platformdirs  # optional: the right folder on macOS and Windows too

        return Path(platformdirs.user_data_dir("freekick", appauthor=False)) / "squad.db"
    except ImportError:
        base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
        return Path(base) / "freekick" / "squad.db"


def now_iso() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _writable(path: Path) -> bool:
    """Write access, by the mode bits too: root passes os.access on a 0444 file,
    and a file the owner marked read-only should stay so."""
    try:
        mode = path.stat().st_mode
    except OSError:
        return False
    return os.access(path, os.W_OK) and bool(mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def _rollback(conn: sqlite3.Connection) -> None:
    """ROLLBACK if a transaction is open; its own failure would hide the first error."""
    if conn.in_transaction:
        with contextlib.suppress(sqlite3.Error):
            conn.execute("ROLLBACK")


# A kick's columns after its line and label: the launch terms, then (schema 2) the
# contact point and what was observed of the flight, NULL where not given.
TERM_COLUMNS = ("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "axis_tilt_deg",
                "rifle_deg")
KICK_COLUMNS = (*TERM_COLUMNS, "contact_left_cm", "contact_up_cm", *OBSERVED_COLUMNS)


def kick_values(k: MeasuredKick) -> tuple:
    """A measured kick as KICK_COLUMNS' values."""
    t, o, contact = k.terms, k.observed, k.contact_cm
    cross = o.cross_yz_m if o is not None else None
    land = o.land_xy_m if o is not None else None
    return (t.speed_mps, t.launch_deg, t.azimuth_deg, t.spin_rpm, t.axis_tilt_deg, t.rifle_deg,
            *(contact or (None, None)), *(cross or (None, None)), *(land or (None, None)),
            o.flight_time_s if o is not None else None)


def kick_from_row(row: Sequence) -> MeasuredKick:
    """(line, label, *KICK_COLUMNS) back to the kick that was saved."""
    line, label, *v = row
    terms = LaunchTerms(*v[:6])
    left, up, cy, cz, lx, ly, time_s = v[6:]
    contact = None if left is None or up is None else (left, up)
    cross = None if cy is None or cz is None else (cy, cz)
    land = None if lx is None or ly is None else (lx, ly)
    observed = None if cross is None and land is None else Observed(cross, land, time_s)
    return MeasuredKick(line, label, terms, observed, contact)


@dataclass(frozen=True)
class SessionRecord:
    id: int
    player: str | None
    started: str
    source: str
    scenario: str
    scenario_json: dict
    kicks: list[MeasuredKick]
    bad_lines: list
    p_goal: float | None


class SquadDB:
    def __init__(self, path: Path | str | None = None, create_folder: bool | None = None,
                 mode: str = "write"):
        """Open (and create, or migrate forward) the database at path (default:
        default_path()). create_folder: make missing parent folders (the default
        location only, unless asked). mode: "write" refuses a file it cannot write;
        "read" opens it read-only and changes nothing on disk (a missing file reads
        as an empty squad, a 0-byte one is refused); "auto" writes when it can and
        reads otherwise (the app showing a read-only backup)."""
        assert mode in ("write", "read", "auto")
        given = path is not None or bool(os.environ.get(ENV_VAR))
        self.path = Path(path) if path is not None else default_path()
        self.lock = threading.RLock()
        self.read_only = False
        self.notice: str | None = None  # one line the command shows (a 0-byte file set up)
        self._copy: faults.ReadOnlyCopy | None = None
        self._conn = self._open(self.path, not given if create_folder is None else create_folder,
                                mode)
        self._identity = self._file_identity()
        self._orphaned = False  # the file was replaced and its connection let go
        self._wal_identity: tuple[int, int] | None = None
        self._shm_identity: tuple[int, int] | None = None
        self._note_sides()

    def _note_sides(self) -> None:
        """The -wal and -shm this connection writes, by device and inode."""
        for suffix, attr in (("-wal", "_wal_identity"), ("-shm", "_shm_identity")):
            try:
                st = os.stat(self.path.with_name(self.path.name + suffix))
            except OSError:
                continue
            setattr(self, attr, (st.st_dev, st.st_ino))

    # ------------------------------------------------------------------ identity
    def _file_identity(self) -> tuple[int, int] | None:
        """(device, inode) of the file at the path, None when there is none."""
        try:
            st = os.stat(self.path)
        except OSError:
            return None
        return (st.st_dev, st.st_ino)

    def _replaced_error(self) -> ClubError:
        gone = "deleted" if self._file_identity() is None else "replaced by another file"
        return self._fail(f"was not changed: the file was {gone} while it was open; "
                          "reopen it", faults.REPLACED)

    def _check_identity(self) -> None:
        """Refuse a change when the file at the path is no longer the one open: a
        backup restored over it (renamed: another inode), or the file deleted. SQLite
        would go on writing into the open, orphaned file, and those changes would be
        gone at the next start. Checked inside the transaction, before COMMIT."""
        if not self.read_only and self._file_identity() != self._identity:
            raise self._replaced_error()

    def _let_go(self) -> None:
        """Close the connection to the orphaned file at once, and remove its -wal
        and -shm. They sit beside the path under the new file's names: any program
        opening the restored file would read the old file's pages from that -wal (the
        test saw the restored backup's 1 kick read as 2). Removed, the restored file
        is read as it was restored; the orphan, which no name leads to, goes with the
        last descriptor."""
        with contextlib.suppress(sqlite3.Error):
            self._conn.close()
        self._drop_copy()
        self._orphaned = True
        # SQLite sees the file moved (SQLITE_READONLY_DBMOVED) and will not checkpoint
        # on close, so the old -wal and -shm stay: removed here, only when they are the
        # very files this connection wrote (their device and inode, as last committed).
        for suffix, known in (("-wal", self._wal_identity), ("-shm", self._shm_identity)):
            side = self.path.with_name(self.path.name + suffix)
            try:
                st = os.stat(side)
            except OSError:
                continue
            if known is not None and (st.st_dev, st.st_ino) == known:
                with contextlib.suppress(OSError):
                    os.unlink(side)

    @property
    def replaced(self) -> bool:
        """True when the file at the path is not the one this connection writes."""
        return not self.read_only and (self._orphaned or self._file_identity() != self._identity)

    def reopen(self) -> None:
        """Open the file now at the path (a restored backup; a new squad database if
        it was deleted), in place of the one open. The old connection is let go
        first (_let_go: its -wal and -shm removed), so they are never read as the new
        file's. A file that is refused (not a squad database, read-only) raises its
        ClubError and leaves this let go: every change is still refused as replaced,
        and kept by the caller, until a reopen succeeds."""
        with self.lock:
            if not self._orphaned:
                self._let_go()
            self.read_only = False
            self._conn = self._open(self.path, False, "write")
            self._identity = self._file_identity()
            self._orphaned = False
            self._wal_identity = self._shm_identity = None
            self._note_sides()

    # ------------------------------------------------------------------ opening
    def _fail(self, problem: str, kind: str | None = None) -> ClubError:
        return ClubError(f"squad database {str(self.path)!r} {problem}", kind,
                         faults.reason(kind, BUSY_TIMEOUT_S) if kind else None)

    def _open(self, path: Path, create_folder: bool, mode: str) -> sqlite3.Connection:
        try:
            if path.is_dir():
                raise self._fail("is a folder; give a file name")
            folder = path.parent
            if not folder.is_dir():
                if mode == "read":
                    return self._empty()
                if not create_folder:
                    raise self._fail(f"cannot be made: the folder {str(folder)!r} does not exist")
                folder.mkdir(parents=True, exist_ok=True)
            exists = path.exists()
            size = path.stat().st_size if exists else 0
            if exists:
                if not path.is_file():
                    raise self._fail("is not a regular file")
                with open(path, "rb") as f:
                    head = f.read(len(SQLITE_MAGIC))
                if head and head != SQLITE_MAGIC:
                    raise self._fail("is not a freekick squad database (not an SQLite file); "
                                     "it was left as it is")
            if exists and size == 0 and mode == "read":
                raise self._fail("is an empty file (0 bytes), not a squad database; it was "
                                 "left as it is (a command that saves, such as `freekick "
                                 "players add`, sets it up as a new one)")
            if not exists and mode == "read":
                return self._empty()  # nothing saved yet: an empty squad, no file made
            writable = _writable(folder) and (not exists or _writable(path))
            if exists and size:
                # Looked at read-only first: a file refused is left byte for byte, WAL too.
                conn, version = self._connect_checked(path)
                if mode == "read" or (mode == "auto" and not writable):
                    self.read_only = True
                    return conn if version else self._empty(conn)
                conn.close()
                self._drop_copy()
                if not _writable(path):
                    raise self._fail("is read-only; the squad database needs write access "
                                     "(copy it, or pick another with --data)", faults.READ_ONLY)
            # WAL keeps its -wal and -shm files beside the database.
            if not _writable(folder):
                raise self._fail(f"cannot be written: the folder {str(folder)!r} is read-only",
                                 faults.READ_ONLY)
        except OSError as exc:
            raise self._fail(f"cannot be opened: {exc.strerror or exc}") from None
        conn = self._guarded(lambda: self._connect_rw(path))
        if exists and size == 0:
            self.notice = (f"squad database {str(path)!r} was an empty file (0 bytes): "
                           "set up as a new squad database")
        return conn

    def _guarded(self, connect):
        """connect(), with SQLite's errors said as the file's problem."""
        try:
            return connect()
        except ClubError:
            raise
        except sqlite3.OperationalError as exc:
            kind = faults.classify(exc, self.path.parent)
            if kind == faults.READ_ONLY:
                raise self._fail("is read-only; the squad database needs write access",
                                 kind) from None
            if kind == faults.LOCKED:
                raise self._fail(f"is busy (another program holds it for over "
                                 f"{BUSY_TIMEOUT_S:g} s)", kind) from None
            if kind == faults.FULL:
                raise self._fail("cannot be set up: the disk is full", kind) from None
            raise self._fail(f"cannot be used: {exc}", kind) from None
        except sqlite3.DatabaseError as exc:
            raise self._fail(f"is corrupt ({exc}); it was left as it is: restore a backup "
                             "or pick another with --data", faults.CORRUPT) from None

    def _connect_checked(self, path: Path) -> tuple[sqlite3.Connection, int]:
        """A read-only connection to a file that passed the checks, and its schema."""
        def connect():
            conn, self._copy = faults.connect_read_only(path, BUSY_TIMEOUT_S)
            try:
                return conn, self._check(conn)
            except BaseException:
                conn.close()
                self._drop_copy()
                raise

        return self._guarded(connect)

    def _connect_rw(self, path: Path) -> sqlite3.Connection:
        conn = sqlite3.connect(str(path), timeout=BUSY_TIMEOUT_S, isolation_level=None,
                               check_same_thread=False)
        try:
            self._migrate(conn, self._check(conn))
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA foreign_keys=ON")
            conn.execute("PRAGMA synchronous=NORMAL")  # WAL: durable at checkpoints, never torn
            return conn
        except BaseException:
            conn.close()
            raise

    def _empty(self, old: sqlite3.Connection | None = None) -> sqlite3.Connection:
        """An empty squad in memory, for reading where no squad was saved yet."""
        if old is not None:
            old.close()
            self._drop_copy()
        self.read_only = True
        conn = sqlite3.connect(":memory:", isolation_level=None, check_same_thread=False)
        self._migrate(conn, 0)
        return conn

    def _drop_copy(self) -> None:
        if self._copy is not None:
            self._copy.remove()
            self._copy = None

    def _check(self, conn: sqlite3.Connection) -> int:
        """The file's schema version (0: a new or empty file), or a refusal."""
        app_id = conn.execute("PRAGMA application_id").fetchone()[0]
        tables = {r[0] for r in conn.execute(
            "SELECT name FROM sqlite_master WHERE type='table'")}
        if app_id == 0 and not tables:
            return 0
        if app_id != APPLICATION_ID or "freekick_schema" not in tables:
            raise self._fail("is an SQLite database but not a freekick squad database; "
                             "it was left as it is")
        row = conn.execute("SELECT MAX(version) FROM freekick_schema").fetchone()
        version = int(row[0] or 0)
        if version > SCHEMA_VERSION:
            raise self._fail(f"was written by a newer freekick (schema {version}; this one "
                             f"reads up to {SCHEMA_VERSION}): upgrade freekick; it was left "
                             "as it is")
        check = conn.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            raise self._fail(f"is corrupt ({str(check)[:120]}); it was left as it is: "
                             "restore a backup or pick another with --data", faults.CORRUPT)
        return version

    @staticmethod
    def _migrate(conn: sqlite3.Connection, version: int) -> None:
        if version == SCHEMA_VERSION:
            return
        conn.execute("BEGIN IMMEDIATE")
        try:
            for v in range(version + 1, SCHEMA_VERSION + 1):
                for statement in MIGRATIONS[v].split(";"):
                    if statement.strip():
                        conn.execute(statement)
                conn.execute("INSERT INTO freekick_schema VALUES (?, ?)", (v, now_iso()))
            conn.execute(f"PRAGMA application_id={APPLICATION_ID}")
            conn.execute("COMMIT")
        except BaseException:
            _rollback(conn)
            raise

    def close(self) -> None:
        with self.lock:
            self._conn.close()
            self._drop_copy()

    def __enter__(self) -> SquadDB:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def write_error(self, exc: sqlite3.Error) -> ClubError:
        """A failed change, said as what is wrong: nothing of it was saved."""
        kind = faults.classify(exc, self.path.parent)
        return self._fail(f"was not changed: {faults.reason(kind, BUSY_TIMEOUT_S)} "
                          f"(SQLite: {exc})", kind)

    @contextlib.contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """One accepted change: all of it is committed, or none of it, and a change
        that is not saved raises a ClubError saying why (its kind: full, read-only,
        locked, corrupt, disk, closed). SQLite rolls a transaction back itself on
        some errors (a full disk at COMMIT): ROLLBACK is run only inside one."""
        with self.lock:
            if self.read_only:
                raise self._fail("is open read-only; nothing was saved", faults.READ_ONLY)
            if self._orphaned:
                raise self._replaced_error()
            try:
                _rollback(self._conn)  # a transaction a failed ROLLBACK left open
                self._conn.execute("BEGIN IMMEDIATE")
            except sqlite3.ProgrammingError:  # closed: the app is stopping under a callback
                raise self._fail("is closed (the app is stopping); nothing was saved",
                                 faults.CLOSED) from None
            except sqlite3.Error as exc:
                raise self.write_error(exc) from None
            try:
                yield self._conn
                self._check_identity()
                self._conn.execute("COMMIT")
                if self._wal_identity is None:  # made by the first change
                    self._note_sides()
            except ClubError as exc:
                _rollback(self._conn)
                if exc.kind == faults.REPLACED:
                    self._let_go()
                raise
            except sqlite3.Error as exc:
                _rollback(self._conn)
                raise self.write_error(exc) from None
            except BaseException:
                _rollback(self._conn)
                raise

    def _query(self, sql: str, args: Sequence = ()) -> list[tuple]:
        with self.lock:
            if self._orphaned:
                raise self._fail("cannot be read: the file was replaced on disk; reopen it",
                                 faults.REPLACED)
            try:
                return self._conn.execute(sql, args).fetchall()
            except sqlite3.DatabaseError as exc:
                raise self._fail(f"cannot be read: {exc}") from None

    # ------------------------------------------------------------------ players
    def save_player(self, profile: PlayerProfile, replace: bool = True) -> None:
        data = json.dumps(profile.to_json())
        with self.transaction() as c:
            exists = c.execute("SELECT 1 FROM players WHERE name=?", (profile.name,)).fetchone()
            if exists and not replace:
                raise ClubError(f"player {profile.name!r} is already in the squad "
                                "(remove it first)")
            c.execute("INSERT INTO players (name, profile, created, updated) VALUES (?,?,?,?) "
                      "ON CONFLICT(name) DO UPDATE SET profile=excluded.profile, "
                      "updated=excluded.updated", (profile.name, data, now_iso(), now_iso()))

    def players(self) -> list[PlayerProfile]:
        out = []
        for name, data in self._query("SELECT name, profile FROM players ORDER BY name"):
            try:
                out.append(from_dict(json.loads(data), fallback_name=name))
            except (ValueError, PlayerError) as exc:
                raise self._fail(f"holds a bad profile for {name!r}: {exc}") from None
        return out

    def player(self, name: str) -> PlayerProfile | None:
        return next((p for p in self.players() if p.name == name), None)

    def remove_player(self, name: str, with_history: bool = False) -> int:
        """Remove a club profile; with_history also its sessions and solves.
        Returns the number of sessions removed."""
        with self.transaction() as c:
            if not c.execute("SELECT 1 FROM players WHERE name=?", (name,)).fetchone():
                raise ClubError(f"no player {name!r} in the squad")
            n = c.execute("SELECT COUNT(*) FROM sessions WHERE player=?", (name,)).fetchone()[0]
            if n and not with_history:
                raise ClubError(f"player {name!r} has {n} saved session(s); remove them too "
                                "(with_history) or keep the player")
            c.execute("DELETE FROM sessions WHERE player=?", (name,))
            c.execute("DELETE FROM solves WHERE player=?", (name,))
            c.execute("DELETE FROM players WHERE name=?", (name,))
        return n

    # ------------------------------------------------------------------ sessions
    def save_session(self, player: str | None, source: str, scenario: str,
                     scenario_json: dict, kicks: Sequence[MeasuredKick],
                     bad_lines: Sequence = (), p_goal: float | None = None,
                     started: str | None = None) -> int:
        """A whole session (an upload) in one transaction; returns its id."""
        with self.transaction() as c:
            cur = c.execute(
                "INSERT INTO sessions (player, started, source, scenario, scenario_json, "
                "bad_lines) VALUES (?,?,?,?,?,?)",
                (player, started or now_iso(), source, scenario, json.dumps(scenario_json),
                 json.dumps([list(b) for b in bad_lines])))
            session_id = int(cur.lastrowid)
            self._insert_kicks(c, session_id, kicks)
            self._set_p_goal(c, session_id, p_goal)
        return session_id

    def add_kick(self, session_id: int | None, kick: MeasuredKick, player: str | None = None,
                 scenario: str = "", scenario_json: dict | None = None,
                 source: str = "entered by hand") -> int:
        """One kick entered by hand: into session_id, or a new session; one
        transaction either way. Returns the session's id."""
        with self.transaction() as c:
            if session_id is None or not c.execute(
                    "SELECT 1 FROM sessions WHERE id=?", (session_id,)).fetchone():
                cur = c.execute(
                    "INSERT INTO sessions (player, started, source, scenario, scenario_json) "
                    "VALUES (?,?,?,?,?)",
                    (player, now_iso(), source, scenario, json.dumps(scenario_json or {})))
                session_id = int(cur.lastrowid)
            self._insert_kicks(c, session_id, [kick])
        return session_id

    def set_p_goal(self, session_id: int, p_goal: float | None) -> None:
        with self.transaction() as c:
            self._set_p_goal(c, session_id, p_goal)

    @staticmethod
    def _set_p_goal(c: sqlite3.Connection, session_id: int, p_goal: float | None) -> None:
        c.execute("UPDATE sessions SET p_goal=? WHERE id=?", (p_goal, session_id))

    @staticmethod
    def _insert_kicks(c: sqlite3.Connection, session_id: int,
                      kicks: Sequence[MeasuredKick]) -> None:
        c.executemany(
            f"INSERT INTO kicks (session_id, line, label, {', '.join(KICK_COLUMNS)}) "
            f"VALUES (?,?,?,{','.join('?' * len(KICK_COLUMNS))})",
            [(session_id, k.line, k.label, *kick_values(k)) for k in kicks])

    def sessions(self, player: str | None | type[Ellipsis] = ...) -> list[SessionRecord]:
        """Sessions by date, oldest first: one player's (None: those with no player),
        or every session when no player is given."""
        columns = ("SELECT id, player, started, source, scenario, scenario_json, bad_lines, "
                   "p_goal FROM sessions")
        if player is ...:
            rows = self._query(columns + " ORDER BY started, id")
        else:
            rows = self._query(columns + " WHERE player IS ? ORDER BY started, id", (player,))
        kicks: dict[int, list[MeasuredKick]] = {r[0]: [] for r in rows}
        if rows:
            where, args = ("", ()) if player is ... else (
                " WHERE session_id IN (SELECT id FROM sessions WHERE player IS ?)", (player,))
            for row in self._query(
                    f"SELECT session_id, line, label, {self._kick_select()} FROM kicks"
                    + where + " ORDER BY id", args):
                if row[0] in kicks:
                    kicks[row[0]].append(kick_from_row(row[1:]))
        return [SessionRecord(r[0], r[1], r[2], r[3], r[4], json.loads(r[5] or "{}"),
                              kicks[r[0]], json.loads(r[6] or "[]"), r[7]) for r in rows]

    def session_kicks(self, session_id: int) -> list[MeasuredKick]:
        return [kick_from_row(r) for r in self._query(
            f"SELECT line, label, {self._kick_select()} FROM kicks WHERE session_id=? "
            "ORDER BY id", (session_id,))]

    def _kick_select(self) -> str:
        """KICK_COLUMNS to SELECT: a file opened read-only is not migrated, so the
        columns an older schema lacks read as NULL (not given)."""
        have = {r[1] for r in self._query("PRAGMA table_info(kicks)")}
        return ", ".join(c if c in have else "NULL" for c in KICK_COLUMNS)

    def session_players(self) -> list[str]:
        """Every player name that has a saved session, by name."""
        return [r[0] for r in self._query(
            "SELECT DISTINCT player FROM sessions WHERE player IS NOT NULL ORDER BY player")]

    def count(self, table: str) -> int:
        assert table in ("players", "sessions", "kicks", "solves", "balls")
        return int(self._query(f"SELECT COUNT(*) FROM {table}")[0][0])

    # ------------------------------------------------------------------ solves
    def save_solve(self, player: str | None, scenario: str, objective: str, report: dict,
                   p_goal: float | None) -> int:
        with self.transaction() as c:
            cur = c.execute("INSERT INTO solves (player, created, scenario, objective, p_goal, "
                            "report) VALUES (?,?,?,?,?,?)",
                            (player, now_iso(), scenario, objective, p_goal, json.dumps(report)))
            return int(cur.lastrowid)

    def solves(self, player: str | None) -> list[dict]:
        rows = self._query("SELECT id, created, scenario, objective, p_goal, report FROM solves "
                           "WHERE player IS ? ORDER BY created, id", (player,))
        return [{"id": r[0], "created": r[1], "scenario": r[2], "objective": r[3],
                 "p_goal": r[4], "report": json.loads(r[5])} for r in rows]

    # ------------------------------------------------------------------ backup
    def backup(self, out: Path) -> None:
        """A consistent copy through SQLite's online backup (the app may be writing).
        It is made beside out under a temporary name and then linked to out, which
        fails if anything appeared there meanwhile: a backup never replaces a file,
        and never writes into a device, a pipe or a socket of that name."""
        out = Path(out)
        if self._orphaned:
            raise self._fail("cannot be backed up: the file was replaced on disk; reopen it",
                             faults.REPLACED)
        if out.exists() or out.is_symlink():
            raise ClubError(f"backup {str(out)!r} exists; give a new file name")
        if not out.parent.is_dir():
            raise ClubError(f"backup {str(out)!r}: the folder {str(out.parent)!r} does not exist")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{out.name[:80]}.", suffix=".part",
                                       dir=out.parent)
            os.close(fd)
        except OSError as exc:
            raise ClubError(f"backup {str(out)!r} cannot be written: "
                            f"{exc.strerror or exc}") from None
        try:
            target = sqlite3.connect(tmp)
            try:
                with self.lock:
                    self._conn.backup(target)
            finally:
                target.close()
            try:
                os.link(tmp, out)  # EEXIST if out appeared meanwhile: nothing is replaced
            except FileExistsError:
                raise
            except OSError as exc:  # a disk without hard links (FAT, some shares)
                if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP,
                                     errno.EMLINK) or os.path.lexists(out):
                    raise
                os.rename(tmp, out)
        except FileExistsError:
            raise ClubError(f"backup {str(out)!r} exists; give a new file name") from None
        except (sqlite3.Error, OSError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
            raise ClubError(f"backup {str(out)!r} cannot be written: {reason}") from None
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
