"""Where the shipped JSON files live, and the one reader for "a shipped name or a
path" used by scenarios, players and keepers."""

from __future__ import annotations

import contextlib
import importlib.resources
import os
import select
import stat
import tempfile
from pathlib import Path
from typing import Any

# The wheel installs the top-level assets/ folder as the package `physics.assets`
# (pyproject.toml maps it with package-dir); an editable install maps the same name to
# the checkout's assets/. Run from a checkout with no install at all (PYTHONPATH=.),
# there is no such package, and the folder beside physics/ is the one.
ASSETS_PACKAGE = "physics.assets"
_SOURCE_TREE_ASSETS = Path(__file__).resolve().parent.parent / "assets"


def assets_dir() -> Path:
    """The shipped data's folder, through importlib.resources (a wheel or an editable
    install alike). Where the physics package imported is a source tree whose assets/ is
    not the one found (no install, or another tree installed editable), that tree's own
    folder wins: its data belongs with its code."""
    try:
        found: Path | None = Path(str(importlib.resources.files(ASSETS_PACKAGE)))
    except ModuleNotFoundError:
        found = None
    if (_SOURCE_TREE_ASSETS / "__init__.py").is_file() and (
            found is None or found.resolve() != _SOURCE_TREE_ASSETS):
        return _SOURCE_TREE_ASSETS
    if found is None:
        raise RuntimeError(f"freekick's shipped data ({ASSETS_PACKAGE}) is not installed: "
                           "reinstall freekick")
    return found


ASSETS_DIR = assets_dir()
# The shipped folders, one home: light to import (the command line lists their names
# in its help before it loads any model).
SCENARIOS_DIR = ASSETS_DIR / "scenarios"
PLAYERS_DIR = ASSETS_DIR / "players"
KEEPERS_DIR = ASSETS_DIR / "keepers"
BALLS_DIR = ASSETS_DIR / "balls"
REALISM_DIR = ASSETS_DIR / "realism"
VALIDATION_DIR = ASSETS_DIR / "validation"
DEFAULT_SCENARIO = "default"


def shipped(directory: Path) -> list[str]:
    return sorted(p.stem for p in directory.glob("*.json"))


def read_named_json(directory: Path, name_or_path: str, kind: str,
                    error: type[ValueError], known: list[str]) -> tuple[Any, Path]:
    """JSON of a shipped file by name (directory/NAME.json), else of a path, read
    with physics.schema's caps (size, depth, BOM); the errors name the file."""
    from physics.schema import read_named

    return read_named(directory, name_or_path, kind, error, known)


# ---------------------------------------------------------------------- outputs and reads
# What a path is, in a coach's words: an output replaces only a regular file, and a
# read of anything else is bounded (a device such as /dev/zero never ends).
_KINDS = ((stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a disk device"),
          (stat.S_ISFIFO, "a pipe"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a folder"))
PIPE_IDLE_S = 10.0  # a pipe that sends nothing for this long is given up on


class FileRefused(ValueError):
    """A path that cannot be read or written as asked: one line, the path named."""


def kind_of(mode: int) -> str | None:
    """'a device', 'a pipe', 'a socket', 'a folder', or None for a regular file."""
    return next((words for test, words in _KINDS if test(mode)), None)


def output_problem(path: Path) -> str | None:
    """Why path cannot take an output, or None. An output may be new or replace a
    regular file; a device, a pipe, a socket or a folder is refused (renaming a file
    over /dev/null would replace the machine's /dev/null when run as root)."""
    try:
        mode = os.stat(path).st_mode  # follows a link: what it points at is what is written
    except FileNotFoundError:
        if os.path.islink(path):  # a dangling link: writing would make its target
            return "is a link to a missing file"
        folder = path.parent
        return None if folder.is_dir() else f"cannot be made: no such folder {folder}"
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the name
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        return f"cannot be looked at ({reason})"
    kind = kind_of(mode)
    return None if kind is None else f"is {kind}, not a regular file; give a file name"


def check_output(path: Path) -> Path:
    """path, or FileRefused naming what it is: checked before any work is done."""
    problem = output_problem(path)
    if problem is not None:
        raise FileRefused(f"{path} {problem}")
    return path


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write data to path whole or not at all: a new file beside it (made with
    O_EXCL, so an existing pipe or device of that name is never opened), synced, then
    renamed over it. The path is checked again just before the rename; a link is
    written through (the file it points at is replaced, the link kept). OSError for
    the disk's own failures (full, read-only), FileRefused for a path that is not a
    regular file."""
    target = Path(os.path.realpath(path))
    check_output(target)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    # The temporary name is kept short: a long output name plus mkstemp's own letters
    # would pass the system's 255-byte limit.
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:80]}.", suffix=".part",
                               dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        if os.path.exists(target):  # the new file took the old one's permissions' place
            with contextlib.suppress(OSError):
                os.chmod(tmp, stat.S_IMODE(os.stat(target).st_mode))
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600, as a plain open would make
        check_output(target)  # it may have changed while the data was written
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def read_limited(path: Path, limit: int, what: str = "file") -> bytes:
    """At most limit bytes of path, or FileRefused: read with a bound, not by the
    file's size, so /dev/zero, /dev/urandom or a growing file cannot fill the memory
    (at most limit + 1 bytes are read). A pipe is read the same way, opened without
    waiting for a writer; one silent for PIPE_IDLE_S is given up on. The errors name
    the path and what it is."""
    shown = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileRefused(f"no such file: {shown}") from None
    except IsADirectoryError:
        raise FileRefused(f"{shown} is a folder, not a {what}") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the name
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise FileRefused(f"cannot read {shown}: {reason}") from None
    try:
        mode = os.fstat(fd).st_mode
        kind = kind_of(mode)
        if kind == "a folder":
            raise FileRefused(f"{shown} is a folder, not a {what}")
        if kind in ("a socket",):
            raise FileRefused(f"{shown} is {kind}, not a {what}")
        pipe = stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)
        if not pipe:  # a regular file or a disk: plain blocking reads
            os.set_blocking(fd, True)
        chunks: list[bytes] = []
        got = 0
        while got <= limit:
            if pipe and not select.select([fd], [], [], PIPE_IDLE_S)[0]:
                raise FileRefused(f"{shown} sent nothing for {PIPE_IDLE_S:g} s")
            try:
                chunk = os.read(fd, min(1 << 20, limit + 1 - got))
            except BlockingIOError:  # select said ready, another reader was faster
                continue
            if not chunk:
                break
            chunks.append(chunk)
            got += len(chunk)
    except OSError as exc:
        raise FileRefused(f"cannot read {shown}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if got > limit:
        where = f" ({kind})" if kind else ""
        raise FileRefused(f"{shown}{where} holds more than {limit:,} bytes, the limit "
                          f"for a {what}")
    return b"".join(chunks)


def read_text_limited(path: Path, limit: int, what: str = "file") -> str:
    """read_limited, decoded as UTF-8 (a byte-order mark dropped)."""
    raw = read_limited(path, limit, what)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FileRefused(f"{path} is not UTF-8 text (byte {exc.start + 1:,})") from None
