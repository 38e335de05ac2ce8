"""What went wrong with the squad database, in plain words: SQLite's error codes
sorted into the few a coach can act on (the disk is full, the file is read-only,
another program holds it, the file is corrupt, the disk failed), and the
read-only opening that leaves a file byte for byte as it was, WAL included."""

from __future__ import annotations

import shutil
import sqlite3
import tempfile
from pathlib import Path

FULL, READ_ONLY, LOCKED, CORRUPT, DISK, CLOSED, REPLACED = (
    "full", "read-only", "locked", "corrupt", "disk", "closed", "replaced")
# SQLite's primary result codes (the low byte of an extended code).
_CODES = {13: FULL, 8: READ_ONLY, 5: LOCKED, 6: LOCKED, 11: CORRUPT, 26: CORRUPT,
          10: DISK, 14: DISK}
LOW_SPACE_BYTES = 1 << 20  # an I/O error with less than this free is a full disk


class ClubError(Exception):
    """The squad database cannot be used: one line naming the file and the problem.
    kind: one of FULL, READ_ONLY, LOCKED, CORRUPT, DISK, CLOSED, REPLACED, or None (the
    request itself was refused); reason: that kind in a few plain words."""

    def __init__(self, message: str, kind: str | None = None, reason: str | None = None):
        super().__init__(message)
        self.kind = kind
        self.reason = reason or message


def reason(kind: str, busy_timeout_s: float) -> str:
    return {
        FULL: "the disk is full",
        READ_ONLY: "the database is read-only",
        LOCKED: f"another program holds the database (waited {busy_timeout_s:g} s)",
        CORRUPT: "the database file is corrupt",
        DISK: "the disk reported an error",
        CLOSED: "the app is stopping",
        # The file at the path is not the one open (a backup restored over it, or it
        # was deleted): a change written now would go into a file nobody sees again.
        REPLACED: "the squad file was replaced on disk; reopen it",
    }[kind]


def classify(exc: sqlite3.Error, folder: Path | None = None) -> str:
    """The kind of a failed write. An I/O error on a disk with almost no room
    left is a full disk (SQLite says SQLITE_IOERR when the -shm cannot grow)."""
    code = getattr(exc, "sqlite_errorcode", None)
    kind = _CODES.get(code & 0xFF) if isinstance(code, int) else None
    if kind is None:
        text = str(exc).lower()
        kind = (FULL if "full" in text else READ_ONLY if "readonly" in text or "read-only"
                in text else LOCKED if "locked" in text or "busy" in text else CORRUPT
                if "malformed" in text or "not a database" in text else DISK)
    if kind == DISK and folder is not None:
        try:
            if shutil.disk_usage(folder).free < LOW_SPACE_BYTES:
                kind = FULL
        except OSError:
            pass
    return kind


class ReadOnlyCopy:
    """A folder holding a copy of a database and its -wal, for a file on a
    read-only disk whose -wal SQLite cannot open without a -shm beside it."""

    def __init__(self, path: Path):
        self.dir = Path(tempfile.mkdtemp(prefix="freekick-ro-"))
        self.path = self.dir / path.name
        shutil.copyfile(path, self.path)
        shutil.copyfile(path.with_name(path.name + "-wal"), self.dir / (path.name + "-wal"))

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


def connect_read_only(path: Path, timeout_s: float) -> tuple[sqlite3.Connection,
                                                             ReadOnlyCopy | None]:
    """A connection that cannot write the file: no checkpoint, no journal, so the
    database and its -wal stay byte for byte as they are. A file with no -wal
    beside it (no program has it open) is opened as immutable, so not even an
    empty -wal or -shm is made beside it. With a -wal, SQLite needs a -shm: on a
    read-only folder, where it cannot make one, a copy of both in a temporary
    folder is read."""
    def connect(p: Path, extra: str = "") -> sqlite3.Connection:
        conn = sqlite3.connect(p.resolve().as_uri() + "?mode=ro" + extra, uri=True,
                               timeout=timeout_s, isolation_level=None,
                               check_same_thread=False)
        try:
            conn.execute("PRAGMA schema_version").fetchone()  # opens the file for real
        except BaseException:
            conn.close()
            raise
        return conn

    if not path.with_name(path.name + "-wal").exists():
        return connect(path, "&immutable=1"), None
    try:
        return connect(path), None
    except sqlite3.OperationalError as exc:
        if getattr(exc, "sqlite_errorcode", 0) & 0xFF != 14:  # not SQLITE_CANTOPEN
            raise
    copy = ReadOnlyCopy(path)
    try:
        return connect(copy.path), copy
    except BaseException:
        copy.remove()
        raise
