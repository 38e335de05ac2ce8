"""Real free-kick shots: reading a shots CSV (the columns of the shared StatsBomb
extraction, assets/realism/README.md) into arrays, with one line per bad row.

The outcome classes are StatsBomb's shot outcomes folded into the five a coach
reads: goal, saved (Saved, Saved to Post, Saved Off Target), blocked, off target
(Off T, Wayward) and woodwork (Post).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics.files import REALISM_DIR
from physics.pitch import GOAL_HALF_WIDTH_M, PITCH_HALF_WIDTH_M, WALL_DISTANCE_M

SHOTS_CSV = REALISM_DIR / "shots_2004_2016.csv"
FREEZE_CSV = REALISM_DIR / "freeze_2004_2016.csv"
CLASSES = ("goal", "saved", "blocked", "off_target", "woodwork")
GOAL, SAVED, BLOCKED, OFF_TARGET, WOODWORK = range(5)
STATSBOMB = {
    "goal": GOAL, "saved": SAVED, "saved to post": SAVED, "saved off target": SAVED,
    "blocked": BLOCKED, "off t": OFF_TARGET, "off target": OFF_TARGET, "wayward": OFF_TARGET,
    "post": WOODWORK, "woodwork": WOODWORK,
}
MAX_DISTANCE_M = 60.0  # a direct free kick from beyond is not a shot on goal
MAX_LATERAL_M = PITCH_HALF_WIDTH_M
MAX_END_Z_M = 60.0  # a shot's end height: far over the bar is still a number
MAX_ROWS = 100_000
MAX_BYTES = 20_000_000
REQUIRED = ("id", "lateral_m", "distance_m")


class ShotsError(ValueError):
    """A shots file that cannot be read at all (the rows' own faults are listed instead)."""


@dataclass(frozen=True)
class Shots:
    """Shots as arrays; `outcome` is an index into CLASSES, or -1 where not given."""

    ids: tuple[str, ...]
    season: tuple[str, ...]
    lateral_m: np.ndarray
    distance_m: np.ndarray
    outcome: np.ndarray
    taker: tuple[str, ...]
    # Where each shot ended (across the goal, same frame as lateral_m, and height),
    # NaN where the file does not say (end_z_m is empty for blocked shots).
    end_y_m: np.ndarray | None = None
    end_z_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        # Built whole: a file without end points has NaN ends, never None.
        nan = np.full(len(self.ids), np.nan)
        if self.end_y_m is None:
            object.__setattr__(self, "end_y_m", nan)
        if self.end_z_m is None:
            object.__setattr__(self, "end_z_m", nan.copy())

    def __len__(self) -> int:
        return len(self.ids)

    def subset(self, mask: np.ndarray) -> Shots:
        idx = np.flatnonzero(mask)
        return Shots(tuple(self.ids[i] for i in idx), tuple(self.season[i] for i in idx),
                     self.lateral_m[idx], self.distance_m[idx], self.outcome[idx],
                     tuple(self.taker[i] for i in idx), self.end_y_m[idx], self.end_z_m[idx])

    @property
    def angle_deg(self) -> np.ndarray:
        """The angle the goal mouth (7.32 m) subtends at each ball."""
        half = GOAL_HALF_WIDTH_M
        a = np.arctan2(self.lateral_m + half, self.distance_m)
        b = np.arctan2(self.lateral_m - half, self.distance_m)
        return np.degrees(np.abs(a - b))

    def counts(self) -> np.ndarray:
        """(5,) shots per class."""
        return np.bincount(self.outcome[self.outcome >= 0], minlength=len(CLASSES))


def _number(text: str, column: str, lo: float, hi: float) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ValueError(f"{column} must be a number in [{lo:g}, {hi:g}] m, "
                         f"got {text[:40]!r}") from None
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"{column} must lie in [{lo:g}, {hi:g}] m, got {text[:40]!r}")
    return value


def parse(text: str, need_outcome: bool = False, source: str = "shots file"
          ) -> tuple[Shots, list[str]]:
    """Shots from CSV text, and one line per row that was skipped (its line number
    and what is wrong). Raises ShotsError when the file as a whole is unusable."""
    if len(text) > MAX_BYTES:
        raise ShotsError(f"{source} is larger than {MAX_BYTES // 1_000_000} MB")
    text = text.lstrip("\ufeff")
    try:
        return _parse_rows(text, need_outcome, source)
    except csv.Error as e:
        raise ShotsError(f"{source} is not a readable CSV file: {e}") from None


def _parse_rows(text: str, need_outcome: bool, source: str) -> tuple[Shots, list[str]]:
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        header = []
    need = (*REQUIRED, "outcome") if need_outcome else REQUIRED
    missing = [c for c in need if c not in header]
    if missing:
        raise ShotsError(f"{source} lacks column(s) {', '.join(missing)} "
                         f"(needs {', '.join(need)})")
    twice = sorted({h for h in header if h and header.count(h) > 1})
    if twice:
        raise ShotsError(f"{source} names the column {twice[0]!r} twice; one column each")

    def rows():
        """(line number of the row's first line in the file, the row as a dict);
        a row with more cells than the header is refused in its own line."""
        start = reader.line_num + 1
        for cells in reader:
            if cells and any(c.strip() for c in cells):
                if len(cells) > len(header):
                    yield start, None, len(cells)
                else:
                    yield start, dict(zip(header, cells, strict=False)), 0  # short: empty
            start = reader.line_num + 1

    ids, seasons, lat, dist, out, takers, skipped = [], [], [], [], [], [], []
    ends_y, ends_z = [], []
    seen: set[str] = set()
    for n, row, extra in rows():
        if len(ids) + len(skipped) >= MAX_ROWS:
            raise ShotsError(f"{source} has more than {MAX_ROWS:,} rows")
        try:
            if row is None:
                raise ValueError(f"{extra} cells where the header names {len(header)}")
            sid = (row.get("id") or "").strip()
            if not sid:
                raise ValueError("id is empty")
            if sid in seen:
                raise ValueError(f"id {sid[:40]!r} appears twice")
            y = _number(row.get("lateral_m") or "", "lateral_m", -MAX_LATERAL_M, MAX_LATERAL_M)
            x = _number(row.get("distance_m") or "", "distance_m", 0.0, MAX_DISTANCE_M)
            if math.hypot(x, y) < WALL_DISTANCE_M:
                raise ValueError("the ball is nearer the goal than a wall may stand (9.15 m)")
            code = -1
            raw = (row.get("outcome") or "").strip()
            if raw:
                key = raw.lower().replace("_", " ")
                if key in STATSBOMB:
                    code = STATSBOMB[key]
                elif need_outcome:  # a prediction does not read it: the row stands
                    raise ValueError(f"outcome {raw[:40]!r} is not one of Goal, Saved, "
                                     "Saved to Post, Saved Off Target, Blocked, Off T, Post")
            elif need_outcome:
                raise ValueError("outcome is empty")
            # Where it ended: optional, and empty for a blocked shot's height.
            end = []
            for col, lo, hi in (("end_y_m", -MAX_LATERAL_M, MAX_LATERAL_M),
                                ("end_z_m", 0.0, MAX_END_Z_M)):
                raw_end = (row.get(col) or "").strip()
                end.append(_number(raw_end, col, lo, hi) if raw_end else math.nan)
        except ValueError as e:
            skipped.append(f"line {n}: {e}; skipped")
            continue
        seen.add(sid)
        ids.append(sid)
        seasons.append((row.get("season") or "").strip())
        lat.append(y)
        dist.append(x)
        out.append(code)
        takers.append((row.get("player") or "").strip())
        ends_y.append(end[0])
        ends_z.append(end[1])
    shots = Shots(tuple(ids), tuple(seasons), np.array(lat, dtype=np.float64),
                  np.array(dist, dtype=np.float64), np.array(out, dtype=np.int64),
                  tuple(takers), np.array(ends_y, dtype=np.float64),
                  np.array(ends_z, dtype=np.float64))
    return shots, skipped


def read(path: str | Path, need_outcome: bool = False) -> tuple[Shots, list[str]]:
    """parse() of a file; a file that cannot be read is one ShotsError line."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_BYTES:
            raise ShotsError(f"{p} is larger than {MAX_BYTES // 1_000_000} MB")
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ShotsError(f"no such file: {p}") from None
    except IsADirectoryError:
        raise ShotsError(f"{p} is a folder, not a CSV file") from None
    except UnicodeDecodeError:
        raise ShotsError(f"{p} is not UTF-8 text") from None
    except OSError as e:
        raise ShotsError(f"cannot read {p}: {e.strerror}") from None
    return parse(text, need_outcome, str(p))


def league_shots() -> Shots:
    """The shipped La Liga shots (StatsBomb open data), every outcome known."""
    shots, skipped = read(SHOTS_CSV, need_outcome=True)
    assert not skipped, skipped  # the shipped file is clean (tests/test_realism.py)
    return shots
