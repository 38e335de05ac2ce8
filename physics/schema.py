"""Strict reading of the JSON inputs (scenarios, player profiles, and the blocks
to come): the text is capped in size and nesting before it is parsed, unknown
keys are refused with the nearest known name, and every number must be finite
and inside a stated range. The helpers raise the caller's own error class, so
each format keeps its one-line messages ("field 'ball.radius' ...")."""

from __future__ import annotations

import difflib
import errno
import json
import math
import numbers
import re
import stat
from collections.abc import Iterable
from pathlib import Path
from typing import Any

# A scenario is about 2 kB and 5 levels deep; these leave room for comments and
# future blocks while refusing files built to exhaust memory or the stack.
MAX_JSON_BYTES = 1_000_000
MAX_JSON_DEPTH = 20
# Integers longer than this are read as floats (so 10**400 becomes inf and is
# refused as not finite) instead of tripping Python's 4300-digit guard or
# overflowing float() later.
MAX_INT_DIGITS = 30


def _int_or_float(text: str) -> int | float:
    return int(text) if len(text.lstrip("-")) <= MAX_INT_DIGITS else float(text)


def depth(value: Any, limit: int) -> int:
    """Nesting depth of parsed JSON, counting no further than limit + 1."""
    if limit < 0:
        return 1
    if isinstance(value, dict):
        return 1 + max((depth(v, limit - 1) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((depth(v, limit - 1) for v in value), default=0)
    return 0


def parse_json(text: str, what: str, error: type[Exception]) -> Any:
    """Parse JSON text (a leading UTF-8 BOM allowed) with the size and depth caps."""
    text = text.removeprefix("\ufeff")
    if len(text) > MAX_JSON_BYTES:
        raise error(f"{what} is {len(text):,} characters; the limit is {MAX_JSON_BYTES:,}")
    try:
        data = json.loads(text, parse_int=_int_or_float)
    except RecursionError:
        raise error(f"{what} is nested too deeply (the limit is {MAX_JSON_DEPTH} levels)"
                    ) from None
    except json.JSONDecodeError as exc:
        raise error(f"{what} is not valid JSON: {exc}") from None
    except ValueError as exc:  # e.g. a number the parser cannot take
        raise error(f"{what} is not valid JSON: {exc}") from None
    if depth(data, MAX_JSON_DEPTH) > MAX_JSON_DEPTH:
        raise error(f"{what} is nested too deeply (the limit is {MAX_JSON_DEPTH} levels)")
    return data


def read_json(path: Path, what: str, error: type[Exception]) -> Any:
    """Parse a JSON file, refusing a directory, an unreadable or an oversized file."""
    label = f"{what} file {short(str(path))}"
    try:
        raw = read_bounded(path, 4 * MAX_JSON_BYTES)  # UTF-8 takes up to 4 bytes a character
        if raw is None:
            raise error(f"{label} is over {4 * MAX_JSON_BYTES:,} bytes; the limit is "
                        f"{MAX_JSON_BYTES:,} characters")
        text = raw.decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise error(f"cannot read {label}: {reason}") from None
    return parse_json(text, label, error)


def read_bounded(path: Path, limit: int) -> bytes | None:
    """A file's bytes, or None when it holds more than limit: read with a bound, not
    by its size, so /dev/zero or a growing file cannot fill the memory."""
    if stat.S_ISFIFO(path.stat().st_mode):  # opening a pipe waits for a writer: a hang
        raise OSError(errno.EINVAL, "a pipe, not a file")
    with path.open("rb") as f:
        raw = f.read(limit + 1)
    return None if len(raw) > limit else raw


def suggest(key: str, known: Iterable[str]) -> str:
    """'; did you mean 'x'?' for the nearest known name, or the list of known names."""
    known = sorted(known)
    near = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if not near:  # case or separators only: 'Aero', 'spin-decay'
        folded = {k.lower().replace("-", "_"): k for k in known}
        hit = folded.get(key.lower().replace("-", "_"))
        near = [hit] if hit else []
    if near:
        return f"; did you mean '{near[0]}'?"
    return f" (known: {', '.join(known)})"


def check_keys(block: dict, known: Iterable[str], path: str, error: type[Exception]) -> None:
    """Refuse a key the format does not have, naming the nearest one it does."""
    known = set(known)
    for key in block:
        if key not in known:
            prefix = f"{path}." if path else ""
            hint = suggest(str(key), known).replace("mean '", f"mean '{prefix}")
            raise error(f"unknown key '{prefix}{printable(key)}'{hint}")


def obj(value: Any, path: str, error: type[Exception], nullable: bool = False
        ) -> dict | None:
    """An object (or None when nullable)."""
    if value is None and nullable:
        return None
    if not isinstance(value, dict):
        kind = "null or an object" if nullable else "an object"
        raise error(f"field '{path}' must be {kind}, got {short(value)}")
    return value


def text(value: Any, path: str, error: type[Exception], max_len: int = 10_000) -> str:
    if not isinstance(value, str):
        raise error(f"field '{path}' must be a string, got {short(value)}")
    if len(value) > max_len:
        raise error(f"field '{path}' is {len(value):,} characters; the limit is {max_len:,}")
    return value


def choice(value: Any, path: str, error: type[Exception], known: Iterable[str]) -> str:
    """One of a set of names; a list or object is a type error, not a crash."""
    known = list(known)
    if not isinstance(value, str):
        raise error(f"field '{path}' must be one of {', '.join(map(repr, known))}, "
                    f"got {short(value)}")
    if value not in known:
        raise error(f"field '{path}' is unknown: {value!r}{suggest(value, known)}")
    return value


def finite(value: object) -> bool:
    """Whether value is a real, finite number: not a bool (numpy's bool is no
    numbers.Real either), not text, not NaN or inf, not an integer too large for a
    float (10**400). The one test every input passes (files, flags, GUI values,
    websocket messages)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond any float
        return False


# A number as a file or a person types it: ASCII digits, an optional sign, point
# and exponent. float() also takes '١٠' (Arabic-Indic), '１０' (full width), '1_0'
# and 'nan', none of which is a reading from a launch monitor or a tapped pixel.
PLAIN_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)


def plain_float(text: str) -> float:
    """text (spaces around it dropped) as a float, or ValueError when it is not
    PLAIN_NUMBER. The result may still be inf ('1e999'): callers check finite."""
    stripped = text.strip()
    if not PLAIN_NUMBER.fullmatch(stripped):
        raise ValueError(f"not a plain number: {stripped[:40]!r}")
    return float(stripped)


def number(value: Any, path: str, error: type[Exception], lo: float | None = None,
           hi: float | None = None, unit: str = "", lo_open: bool = False) -> float:
    """A finite number in [lo, hi] ((lo, hi] with lo_open), as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"field '{path}' must be a number, got {short(value)}")
    if not finite(value):
        raise error(f"field '{path}' must be a finite number, got {short(value)}")
    x = float(value)
    below = lo is not None and (x <= lo if lo_open else x < lo)
    if below or (hi is not None and x > hi):
        raise error(f"field '{path}' must lie in {interval(lo, hi, unit, lo_open)}, "
                    f"got {x:g}")
    return x


def integer(value: Any, path: str, error: type[Exception], lo: int, hi: int) -> int:
    """A whole number in [lo, hi] (a float such as 24.0 is refused: it is a typo)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise error(f"field '{path}' must be a whole number, got {short(value)}")
    if not lo <= value <= hi:
        raise error(f"field '{path}' must lie in {lo:,}-{hi:,}, got {short(value)}")
    return value


def interval(lo: float | None, hi: float | None, unit: str = "", lo_open: bool = False) -> str:
    left = "(" if lo_open else "["
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}]" + (f" {unit}" if unit else "")


def printable(value: Any, limit: int = 80) -> str:
    """Text for a one-line message: control characters escaped, long text cut."""
    text = str(value)
    if not text.isprintable():
        text = text.encode("unicode_escape").decode("ascii")
    return text if len(text) <= limit else text[: limit - 3] + "..."


def short(value: Any, limit: int = 60) -> str:
    """repr() cut to a line: a 5,000-digit number or a huge list stays readable."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**MAX_INT_DIGITS:
        return "an integer too large"
    try:
        r = repr(value)
    except ValueError:  # an int too long for repr
        return "a number too long to print"
    return r if len(r) <= limit else r[: limit - 3] + "..."


def read_named(directory: Path, name_or_path: str, kind: str, error: type[Exception],
               known: list[str]) -> tuple[Any, Path]:
    """JSON of a shipped file by name (directory/NAME.json), else of a path; the
    errors name the file and say what is shipped."""
    if not isinstance(name_or_path, str) or not name_or_path or len(name_or_path) > 4096:
        raise error(f"no {kind} named {short(name_or_path)} (shipped: {', '.join(known)})")
    path = directory / f"{name_or_path}.json"
    try:
        shipped = "/" not in name_or_path and path.is_file()
    except (OSError, ValueError):  # a name with a NUL byte or too long for the OS
        shipped = False
    if not shipped:
        path = Path(name_or_path)
        try:
            is_dir = path.is_dir()
            exists = path.exists()
        except (OSError, ValueError):
            is_dir = exists = False
        if is_dir:
            raise error(f"{kind} {name_or_path!r} is a folder, not a JSON file")
        if not exists:
            raise error(f"no {kind} named {short(name_or_path)} (shipped: {', '.join(known)}) "
                        "and no such file")
    return read_json(path, kind, error), path


