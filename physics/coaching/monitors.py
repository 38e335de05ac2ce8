"""Launch-monitor exports read as sessions: TrackMan-style and FlightScope-style CSV
files, recognised by their headers, their rows turned into freekick's columns with
the signs and units of the model's frame (docs/formats.md gives the mapping and its
sources).

The two frames differ in the sideways signs. freekick's azimuth is positive to the
kicker's left and its spin-axis tilt is +90 for a ball that curls left (physics/
launch.py). TrackMan's Launch Direction is positive to the right of the target line,
and its Spin Axis is positive for a ball that curves right; FlightScope's Launch H and
Spin Axis read the same way (or carry an R / L suffix). So both flip:

    azimuth_deg   = -launch direction
    axis_tilt_deg = -spin axis        (0: pure backspin in both)

Ball speed comes in the unit its header names (mph, km/h or m/s); a header with no
unit is refused, since 60 mph and 60 km/h are both kicks.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from physics import limits, schema
from physics.kick import KickError

MPS_PER = {"mph": 0.44704, "kmh": 1 / 3.6, "mps": 1.0}
UNIT_WORDS = {"mph": "mph", "km/h": "kmh", "kmh": "kmh", "kph": "kmh", "km/hr": "kmh",
              "m/s": "mps", "mps": "mps", "ms": "mps"}

# Each monitor's names for the five terms (lower case, units stripped), in order:
# ball speed, launch angle, launch direction, spin rate, spin axis.
TERMS = ("speed", "launch", "direction", "spin", "axis")
NAMES = {
    "TrackMan": {"speed": ("ball speed", "ballspeed"),
                 "launch": ("launch angle", "launchangle"),
                 "direction": ("launch direction", "launchdirection"),
                 "spin": ("spin rate", "spinrate"), "axis": ("spin axis", "spinaxis")},
    "FlightScope": {"speed": ("ball", "ball speed"), "launch": ("launch v", "vert. launch"),
                    "direction": ("launch h", "horiz. launch"),
                    "spin": ("spin", "spin rate"), "axis": ("spin axis",)},
}
LABEL_NAMES = ("shot", "shot #", "no.", "no", "id", "stroke", "stroke no", "shot no")
READS = ("Ball Speed (mph, km/h or m/s), Launch Angle, Launch Direction, Spin Rate (rpm), "
         "Spin Axis")


def split_header(cell: str) -> tuple[str, str | None]:
    """'Ball Speed [mph]' -> ('ball speed', 'mph'); the unit in (), [] or after a
    comma ('Ball Speed, mph')."""
    text = cell.strip().lower()
    unit = None
    m = re.match(r"^(.*?)\s*[\(\[]\s*([^\)\]]*)\s*[\)\]]\s*$", text) or \
        re.match(r"^([^,]*?)\s*,\s*([^,]+?)\s*$", text)
    if m:
        text, unit = m.group(1), m.group(2)
    text = re.sub(r"[\s_]+", " ", text).strip()
    return text, unit


DASHES = re.compile(r"[-\u2010-\u2015\u2212]+")  # '-', '--', an en or em dash: no reading
# A units row's cell: '[mph]', '(deg)', 'rpm', '°', '%': words or symbols, no digit.
UNIT_CELL = re.compile(r"[\[(]?\s*[^\W\d_][^\d\[\]()]*[\])]?|[\[(]?\s*[°%]\s*[\])]?")


@dataclass(frozen=True)
class Monitor:
    """One recognised export: the monitor's name, the header cell of each term, the
    label's column (if any), and ball speed's factor to m/s (None: a units row gives it)."""

    name: str
    columns: dict[str, str]
    label: str | None
    speed_to_mps: float | None

    def translate(self, row: dict) -> dict[str, str]:
        """A row of the export as freekick's columns (text, as physics.coaching.session reads)."""
        if self.speed_to_mps is None:
            raise KickError("ball speed has no unit")
        out = {"label": (row.get(self.label) or "").strip() if self.label else ""}
        speed = self._number(row, "speed")
        launch = self._number(row, "launch")
        direction = self._number(row, "direction", sided=True)
        spin = self._number(row, "spin")
        axis = self._number(row, "axis", sided=True)
        if speed is None:  # said in the export's words, not freekick's column
            raise KickError(f"column '{self.columns['speed']}' has no reading in this row")
        out["speed_mps"] = repr(speed * self.speed_to_mps)
        out["launch_deg"] = "" if launch is None else repr(launch)
        out["azimuth_deg"] = "" if direction is None else repr(0.0 - direction)  # + right -> + left
        out["spin_rpm"] = "" if spin is None else repr(spin)
        # + curves right -> + curls left; bounded to [-180, 180] when read, not wrapped
        out["axis_tilt_deg"] = "" if axis is None else repr(0.0 - axis)
        return out

    def _number(self, row: dict, term: str, sided: bool = False) -> float | None:
        name = self.columns[term]
        raw = (row.get(name) or "").strip()
        if raw == "" or DASHES.fullmatch(raw):  # a dash: the monitor had no reading
            return None
        sign = 1.0
        if sided:  # FlightScope's "3.2 R" / "1.5 L"
            m = re.fullmatch(r"(.*?)\s*([LRlr])", raw)
            if m:
                if m.group(1).strip()[:1] in "+-\u2212":
                    raise KickError(f"column '{name}' has both a sign and a side: "
                                    f"{raw[:40]!r}; give one (3.2 L or -3.2)")
                raw, sign = m.group(1), (1.0 if m.group(2).upper() == "R" else -1.0)
        raw = raw.replace("°", "").strip()
        try:
            value = schema.plain_float(raw)  # ASCII digits only (physics/schema.py)
        except ValueError:
            raise KickError(f"column '{name}' is not a number: {raw[:40]!r}") from None
        if not math.isfinite(value):
            raise KickError(f"column '{name}' must be finite, got {raw[:40]!r}")
        if term == "axis" and not limits.KICK.axis_tilt_deg.contains(value):
            # Not wrapped: 1e308 is no angle, and 270 is a typing slip more often
            # than -90.
            raise KickError(f"column '{name}' must lie in "
                            f"{limits.KICK.axis_tilt_deg.words()}, got {raw[:40]!r}")
        return sign * value


def recognise(header: list[str]) -> Monitor | None:
    """The monitor whose export this header is (all five terms found), else None.
    Two columns for one term (two 'Ball Speed (mph)', or one in mph and one in km/h)
    are refused: which one to read is not clear."""
    split = [(cell, *split_header(cell)) for cell in header]
    for name, names in NAMES.items():
        columns = {}
        for term in TERMS:
            hits = [cell for cell, text, _ in split if text in names[term]]
            if not hits:
                break
            columns[term] = hits
        else:
            first = {term: hits[0] for term, hits in columns.items()}
            if name == "FlightScope" and split_header(first["speed"])[0] == "ball speed" and \
                    split_header(first["direction"])[0] == "launch direction":
                continue  # TrackMan's names: read as TrackMan
            for term in columns:  # any monitor's name for the term: 'Ball' beside 'Ball Speed'
                names_any = {n for names_ in NAMES.values() for n in names_[term]}
                columns[term] = [cell for cell, text, _ in split if text in names_any]
            for term, hits in columns.items():
                if len(hits) > 1:
                    raise KickError(f"this {name} export has {len(hits)} columns for "
                                    f"{WORDS[term]} ({', '.join(map(repr, hits))}): which one "
                                    "to read is not clear; keep one")
            labels = [cell for cell, text, _ in split if text in LABEL_NAMES]
            return Monitor(name, first, labels[0] if labels else None,
                           speed_factor(split_header(first["speed"])[1]))
    return None


WORDS = {"speed": "ball speed", "launch": "launch angle", "direction": "launch direction",
         "spin": "spin rate", "axis": "spin axis"}


def speed_factor(unit: str | None) -> float | None:
    if unit is None:
        return None
    key = UNIT_WORDS.get(unit.strip().lower().replace(" ", ""))
    if key is None:
        raise KickError(f"ball speed's unit {unit!r} is not one freekick reads (mph, km/h, m/s)")
    return MPS_PER[key]


def is_units_row(monitor: Monitor, row: dict) -> bool:
    """A row of units under the header ('[mph]', '[deg]', '[rpm]', as TrackMan's exports
    have), not of numbers: at least one cell reads as a unit and none as a number. A
    row of dashes is a kick with no readings, not a units row."""
    cells = [(row.get(c) or "").strip() for c in monitor.columns.values()]
    units = [c for c in cells if UNIT_CELL.fullmatch(c)]
    return bool(units) and not any(re.match(r"^[-+]?\.?\d", c) for c in cells)


def with_units_row(monitor: Monitor, row: dict) -> Monitor:
    """The monitor with ball speed's unit read from a units row. A header and a units
    row that name different units are refused: 60 read as km/h where the header says
    mph is a kick of 16.7 m/s, not 26.8."""
    unit = (row.get(monitor.columns["speed"]) or "").strip().strip("[]()").strip()
    if not unit or DASHES.fullmatch(unit):
        return monitor
    factor = speed_factor(unit)
    if monitor.speed_to_mps is not None and factor != monitor.speed_to_mps:
        header_unit = split_header(monitor.columns["speed"])[1]
        raise KickError(f"the header says ball speed in {header_unit}, the units row under "
                        f"it says {unit}: which is meant is not clear; keep one")
    return Monitor(monitor.name, monitor.columns, monitor.label, factor)
