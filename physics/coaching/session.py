"""Measured kicks: one kick from a launch monitor, or a session of them from a
CSV file; each flown, compared with the optimum in the player's words, and the
session summarised (mean and spread per term), which calibrates a profile.

CSV columns (docs/players.md), one row per kick, a header row first:

    label          optional, any text
    speed_mps      ball speed, m/s (or speed_kmh, km/h)
    launch_deg     launch angle above the horizontal
    azimuth_deg    horizontal direction from the line ball -> target, + to the left
    spin_rpm       spin rate, rpm
    axis_tilt_deg  spin-axis tilt: 0 backspin, +90 curls left, -90 curls right, 180 topspin
    rifle_deg      optional, spin axis out of the plane normal to the flight
    contact_left_cm, contact_up_cm
                   optional: where the foot met the ball, seen from behind it; used
                   when spin_rpm and axis_tilt_deg are left empty (one impulse on a
                   thin shell, the inverse of physics.kick.strike)
    cross_y_m, cross_z_m
                   optional, observed: where the ball crossed the goal line, in the
                   scenario's frame (y across the goal, + to the kicker's right; z its
                   height), for calibrating the ball (physics/coaching/ball_fit.py)
    land_x_m, land_y_m
                   optional, observed: where it first touched the ground (the frame's x, y)
    flight_time_s  optional, observed: time from the strike to that crossing or landing
    line, outcome, end_x_m, end_y_m, end_z_m, miss_cm, correction
                   optional: what freekick's own session CSV adds (physics/coaching/export.py), so
                   an exported session reads back: `line` is kept as the kick's line in
                   the first file, the rest is the model's and is flown again

A bad row (a missing value, a non-number, an impossible value) is reported with
its line number, and the good rows still load.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from physics import limits, schema
from physics.coaching import monitors
from physics.coaching.formats import rounded
from physics.flight import Flight, simulate
from physics.kick import (
    SHELL_INERTIA_FACTOR,
    Kick,
    KickError,
    LaunchTerms,
    flight_frame,
    from_launch_terms,
    to_launch_terms,
)
from physics.player import PlayerProfile, Scatter
from physics.scenario import Scenario

TERM_COLUMNS = ("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "axis_tilt_deg")
OBSERVED_COLUMNS = ("cross_y_m", "cross_z_m", "land_x_m", "land_y_m", "flight_time_s")
CONTACT_COLUMNS = ("contact_left_cm", "contact_up_cm")
# Written by physics.coaching.export.session_csv beside the kick: the model's results, which a
# session read back flies again (and `line`, the kick's line in the first file).
EXPORT_COLUMNS = ("line", "outcome", "end_x_m", "end_y_m", "end_z_m", "miss_cm", "correction")
OPTIONAL_COLUMNS = ("label", "speed_kmh", "rifle_deg", *CONTACT_COLUMNS, *OBSERVED_COLUMNS,
                    *EXPORT_COLUMNS)


class SessionError(ValueError):
    """A session file that cannot be read at all (no header, no known columns)."""


@dataclass(frozen=True)
class Observed:
    """What was seen of a measured kick's flight: where it crossed the goal line or
    where it landed (one of the two), and optionally when."""

    cross_yz_m: tuple[float, float] | None = None
    land_xy_m: tuple[float, float] | None = None
    flight_time_s: float | None = None

    @property
    def count(self) -> int:
        """How many numbers were observed (the residuals it gives a fit)."""
        return 2 * (self.cross_yz_m is not None) + 2 * (self.land_xy_m is not None) + (
            self.flight_time_s is not None)


@dataclass(frozen=True)
class MeasuredKick:
    line: int  # in the file (1 = the header), or 0 for one entered by hand
    label: str
    terms: LaunchTerms
    observed: Observed | None = None
    # Where the foot met the ball (left, up) in cm, seen from behind, when it was given.
    contact_cm: tuple[float, float] | None = None


@dataclass
class Session:
    kicks: list[MeasuredKick] = field(default_factory=list)
    errors: list[tuple[int, str]] = field(default_factory=list)  # (line, message)


def spin_from_contact(speed_mps: float, launch_deg: float, left_cm: float, up_cm: float,
                      radius_m: float) -> tuple[float, float]:
    """(spin rpm, axis tilt deg) of one impulse through the contact point, the inverse
    of `physics.kick.strike`: I omega = r x m v with I = (2/3) m R^2."""
    left, up = left_cm / 100.0, up_cm / 100.0
    if left * left + up * up > radius_m * radius_m:
        raise KickError(f"the contact point ({left_cm:g}, {up_cm:g}) cm lies off the ball "
                        f"(radius {radius_m * 100:g} cm)")
    elev = math.radians(launch_deg)
    f, l_vec, u_vec = flight_frame(np.array([math.cos(elev), 0.0, math.sin(elev)]))
    r = left * l_vec + up * u_vec - math.sqrt(radius_m**2 - left**2 - up**2) * f
    omega = np.cross(r, speed_mps * f) / (SHELL_INERTIA_FACTOR * radius_m**2)
    spin = float(np.linalg.norm(omega))
    if spin == 0.0:
        return 0.0, 0.0
    tilt = math.degrees(math.atan2(omega @ u_vec, -(omega @ l_vec)))
    return spin * 60.0 / (2.0 * math.pi), tilt


def check_terms(t: LaunchTerms) -> None:
    """Raise KickError for a kick no player can strike."""
    k = limits.KICK  # the one table (physics/limits.py)
    top_mps = k.speed_kmh.hi / 3.6
    if not t.speed_mps > 0:
        raise KickError(f"speed must be positive, got {t.speed_mps:g} m/s")
    if t.speed_mps > top_mps:
        raise KickError(f"speed {t.speed_mps:g} m/s is beyond any human kick ({top_mps:g} m/s)")
    for name, value, allowed in (("launch_deg", t.launch_deg, k.launch_deg),
                                 ("azimuth_deg", t.azimuth_deg, k.aim_deg),
                                 ("rifle_deg", t.rifle_deg, limits.RIFLE_DEG)):
        if not allowed.contains(value):
            lo, hi = ("(" if allowed.lo_open else "["), (")" if allowed.hi_open else "]")
            raise KickError(f"{name} must lie in {lo}{allowed.lo:g}, {allowed.hi:g}{hi}, "
                            f"got {value:g}")
    if t.spin_rpm < 0:
        raise KickError(f"spin_rpm must not be negative, got {t.spin_rpm:g}")
    if t.spin_rpm > k.spin_rpm.hi:
        raise KickError(f"spin_rpm {t.spin_rpm:g} is beyond any kick ({k.spin_rpm.hi:g} rpm)")


def _cell(row: dict, name: str) -> float | None:
    raw = row.get(name)
    if raw is None or raw.strip() == "":
        return None
    if len(raw) > MAX_CELL_CHARS:
        raise KickError(f"column '{name}' is {len(raw):,} characters; the limit is "
                        f"{MAX_CELL_CHARS}")
    try:
        value = float(raw)
    except ValueError:
        raise KickError(f"column '{name}' is not a number: {raw.strip()!r}") from None
    if not math.isfinite(value):
        raise KickError(f"column '{name}' must be finite, got {raw.strip()!r}")
    return value


def parse_row(row: dict, line: int, radius_m: float) -> MeasuredKick:
    if None in row:  # more cells than header columns
        raise KickError("the row has more cells than the header")
    speed = _cell(row, "speed_mps")
    kmh = _cell(row, "speed_kmh")
    if speed is None and kmh is not None:
        speed = kmh / 3.6
    launch = _cell(row, "launch_deg")
    azimuth = _cell(row, "azimuth_deg")
    spin = _cell(row, "spin_rpm")
    tilt = _cell(row, "axis_tilt_deg")
    rifle = _cell(row, "rifle_deg") or 0.0
    for name, value in (("speed_mps", speed), ("launch_deg", launch),
                        ("azimuth_deg", azimuth)):
        if value is None:
            raise KickError(f"column '{name}' is missing")
    left = _cell(row, "contact_left_cm")
    up = _cell(row, "contact_up_cm")
    if (left is None) != (up is None):
        raise KickError("columns 'contact_left_cm' and 'contact_up_cm' go together: give both "
                        "or neither")
    contact = None if left is None else (left, up)
    if spin is None or tilt is None:
        if contact is None:
            raise KickError("columns 'spin_rpm' and 'axis_tilt_deg' are missing (give them, "
                            "or the contact point 'contact_left_cm' and 'contact_up_cm')")
        spin, tilt = spin_from_contact(speed, launch, left, up, radius_m)
        # At the resolution a measured spin has (physics/coaching/formats.py): the session CSV
        # writes it so, and the kick read back from that file is then this very kick.
        spin, tilt = rounded("spin_rpm", spin), rounded("axis_tilt_deg", tilt)
    elif contact is not None and math.hypot(*contact) > radius_m * 100:
        raise KickError(f"the contact point ({left:g}, {up:g}) cm lies off the ball "
                        f"(radius {radius_m * 100:g} cm)")
    label = (row.get("label") or "").strip()
    if len(label) > MAX_CELL_CHARS:
        raise KickError(f"column 'label' is {len(label):,} characters; the limit is "
                        f"{MAX_CELL_CHARS}")
    terms = LaunchTerms(speed, launch, azimuth, spin, tilt, rifle)
    check_terms(terms)
    first_line = _cell(row, "line")  # a session exported by freekick keeps its first lines
    if first_line is not None:
        if first_line != int(first_line) or not 0 <= first_line <= 10 * MAX_ROWS:
            raise KickError(f"column 'line' must be a line number, got {first_line:g}")
        line = int(first_line)
    return MeasuredKick(line, label or f"kick {line - 1}", terms, parse_observed(row),
                        contact)


def parse_observed(row: dict) -> Observed | None:
    """The optional observation columns: each in range, pairs given whole, and a
    crossing or a landing (not both: a ball that crossed the line landed behind it)."""
    values = {}
    for name, r in limits.OBSERVED.items():  # by column
        v = _cell(row, name)
        if v is not None and not r.contains(v):
            raise KickError(f"column '{name}' must lie in [{r.lo:g}, {r.hi:g}] {r.unit}, "
                            f"got {v:g}")
        values[name] = v
    for a, b in (("cross_y_m", "cross_z_m"), ("land_x_m", "land_y_m")):
        if (values[a] is None) != (values[b] is None):
            raise KickError(f"columns '{a}' and '{b}' go together: give both or neither")
    cross = None if values["cross_y_m"] is None else (values["cross_y_m"], values["cross_z_m"])
    land = None if values["land_x_m"] is None else (values["land_x_m"], values["land_y_m"])
    if cross is not None and land is not None:
        raise KickError("give where the ball crossed the goal line or where it landed, not both")
    if cross is None and land is None:
        if values["flight_time_s"] is not None:
            raise KickError("column 'flight_time_s' needs the crossing (cross_y_m, cross_z_m) "
                            "or the landing (land_x_m, land_y_m) it is the time of")
        return None
    return Observed(cross, land, values["flight_time_s"])


# Bounds of a session file: a coach's session is tens of kicks, so a thousand rows
# and 200 characters a cell leave room while keeping a crafted upload's memory
# (every kick is flown and drawn) and time small.
MAX_ROWS = 1000
MAX_CELL_CHARS = 200
MAX_CSV_BYTES = limits.MAX_SESSION_CSV_BYTES
MAX_LINE_CHARS = 2000


def read_csv(text: str, radius_m: float = 0.11) -> Session:
    """A session from CSV text; bad rows go to `errors` with their line numbers.

    Refused whole (SessionError): an empty, oversized or header-only file, an unknown
    or repeated column, more than MAX_ROWS rows, or a cell over MAX_CELL_CHARS.
    """
    if len(text) > MAX_CSV_BYTES:
        raise SessionError(f"the CSV file is {len(text):,} characters; the limit is "
                           f"{MAX_CSV_BYTES:,} (about {MAX_ROWS} kicks)")
    text = text.removeprefix("\ufeff")
    for number, line in enumerate(text.splitlines(), 1):
        if len(line) > MAX_LINE_CHARS:  # checked before csv reads a giant cell
            raise SessionError(f"line {number} is {len(line):,} characters; the limit is "
                               f"{MAX_LINE_CHARS:,} (a cell holds at most {MAX_CELL_CHARS})")
    reader = csv.DictReader(io.StringIO(text))
    session = Session()
    rows = 0
    try:
        header = [h.strip() for h in (reader.fieldnames or [])]
        monitor = _monitor(header)
        if monitor is None:
            _check_header(header)
        reader.fieldnames = header
        for row in reader:
            line = reader.line_num
            if all((v or "").strip() == "" for k, v in row.items() if k is not None):
                continue  # a blank line
            if monitor is not None and rows == 0 and monitors.is_units_row(monitor, row):
                try:
                    monitor = monitors.with_units_row(monitor, row)
                except KickError as exc:
                    raise SessionError(f"line {line}: {exc}") from None
                continue
            if monitor is not None and monitor.speed_to_mps is None:
                raise SessionError(f"this {monitor.name} export does not say ball speed's "
                                   f"unit: name it in the header, e.g. "
                                   f"'{monitor.columns['speed']} (mph)', or km/h or m/s")
            rows += 1
            if rows > MAX_ROWS:
                raise SessionError(f"the CSV file has more than {MAX_ROWS} kicks; split the "
                                   "session")
            try:
                if monitor is not None:
                    if None in row:
                        raise KickError("the row has more cells than the header")
                    row = monitor.translate(row)
                session.kicks.append(parse_row(row, line, radius_m))
            except KickError as exc:
                session.errors.append((line, str(exc)))
    except csv.Error as exc:  # a NUL byte, a cell over csv's own limit, a bad quote
        raise SessionError(f"line {reader.line_num}: not readable as CSV ({exc})") from None
    if rows == 0:
        raise SessionError("the CSV file has a header but no kicks: add one row per kick")
    return session


def _monitor(header: list[str]) -> monitors.Monitor | None:
    """A launch monitor's export (physics/coaching/monitors.py) when the header is not ours."""
    if any(h in TERM_COLUMNS or h == "speed_kmh" for h in header):
        return None
    try:
        return monitors.recognise(header)
    except KickError as exc:
        raise SessionError(str(exc)) from None


def _check_header(header: list[str]) -> None:
    if not header or all(h == "" for h in header):
        raise SessionError("the CSV file is empty: it needs a header row "
                           f"({', '.join(TERM_COLUMNS)})")
    for h in header:
        if len(h) > MAX_CELL_CHARS:
            raise SessionError(f"a header cell is {len(h):,} characters; the limit is "
                               f"{MAX_CELL_CHARS}")
    known = TERM_COLUMNS + OPTIONAL_COLUMNS
    unknown = [h for h in header if h not in known]
    if unknown:
        near = schema.suggest(unknown[0], known)
        raise SessionError(f"unknown column {unknown[0]!r} in the header{near}"
                           if near.startswith(";") else
                           f"unknown column(s) {', '.join(map(repr, unknown))} in the header "
                           f"(freekick reads: {', '.join(known)}; or a TrackMan- or "
                           f"FlightScope-style export: {monitors.READS})")
    repeated = sorted({h for h in header if header.count(h) > 1})
    if repeated:
        raise SessionError(f"column(s) {', '.join(map(repr, repeated))} appear more than once "
                           "in the header: which one to read is not clear")
    if "speed_mps" not in header and "speed_kmh" not in header:
        raise SessionError("the header has no 'speed_mps' or 'speed_kmh' column")
    for name in ("launch_deg", "azimuth_deg"):
        if name not in header:
            raise SessionError(f"the header has no '{name}' column")


def correction(measured: LaunchTerms, optimum: LaunchTerms) -> str:
    """What to change, in the player's words, to turn the measured kick into the optimum."""
    parts = []
    d_speed = optimum.speed_mps - measured.speed_mps
    if abs(d_speed) >= 0.1:
        parts.append(f"{d_speed:+.1f} m/s ({d_speed * 3.6:+.0f} km/h)")
    d_aim = optimum.azimuth_deg - measured.azimuth_deg
    if abs(d_aim) >= 0.1:
        parts.append(f"aim {abs(d_aim):.1f} deg further {'left' if d_aim > 0 else 'right'}")
    d_launch = optimum.launch_deg - measured.launch_deg
    if abs(d_launch) >= 0.1:
        parts.append(f"launch {abs(d_launch):.1f} deg {'higher' if d_launch > 0 else 'lower'}")
    d_spin = (optimum.spin_rpm - measured.spin_rpm) / 60.0
    if abs(d_spin) >= 0.05:
        parts.append(f"{abs(d_spin):.1f} rev/s {'more' if d_spin > 0 else 'less'} spin")
    d_tilt = (optimum.axis_tilt_deg - measured.axis_tilt_deg + 180.0) % 360.0 - 180.0
    if abs(d_tilt) >= 1.0 and optimum.spin_rpm > 0:
        # Tilt runs from backspin (0) through curl-left (+90): anticlockwise seen from behind.
        turn = "anticlockwise" if d_tilt > 0 else "clockwise"
        parts.append(f"tilt the spin axis {abs(d_tilt):.0f} deg {turn} (seen from behind the ball)")
    return ", ".join(parts) if parts else "nothing: this is the kick"


@dataclass(frozen=True)
class FlownKick:
    kick: MeasuredKick
    flight: Flight
    correction: str


def fly_session(scenario: Scenario, session: Session, optimum: Kick | None) -> list[FlownKick]:
    """Fly every kick of a session; corrections are towards `optimum` (if given)."""
    target = (to_launch_terms(optimum, scenario.ball_position_m, scenario.target_m)
              if optimum is not None else None)
    out = []
    for m in session.kicks:
        kick = from_launch_terms(m.terms, scenario.ball_position_m, scenario.target_m)
        flight = simulate(scenario, kick)
        text = correction(m.terms, target) if target is not None else "solve first for a correction"
        out.append(FlownKick(m, flight, text))
    return out


# "His kind of kick" (issue 29): the box the solve for his optimum searches, around his
# mean kick in the genes of eq. (4.5). Each direction component +-0.1 is about +-6 deg
# of aim or launch; each axis component +-0.5 lets the spin axis tilt up to about 30 deg
# either way, so a topspin dipper stays a dipper and a curler a curler; speed and spin
# as a player varies them from kick to kick. Compared with the one global optimum (a
# sidespin curler for the example session's topspin dippers, 99-128 deg of axis away),
# a player is told to change what he can.
HIS_KIND_SPEED_MPS = 4.0
HIS_KIND_DIRECTION = 0.1
HIS_KIND_SPIN_SHARE = 0.4
HIS_KIND_AXIS = 0.5
# The global optimum is described beside his only when it scores this much more often.
BETTER_BY = 0.05


def mean_kick(scenario: Scenario, kicks: list[MeasuredKick]) -> Kick:
    """The session's mean kick (the tilt's circular mean) as a kick."""
    s = summary(kicks)
    terms = LaunchTerms(speed_mps=s["speed_mps"]["mean"], launch_deg=s["launch_deg"]["mean"],
                        azimuth_deg=s["azimuth_deg"]["mean"], spin_rpm=s["spin_rpm"]["mean"],
                        axis_tilt_deg=s["tilt_deg"]["mean"])
    return from_launch_terms(terms, scenario.ball_position_m, scenario.target_m)


def his_kind_bounds(mean: Kick, base: np.ndarray) -> np.ndarray:
    """The search box of his kind of kick: around his mean kick's genes, inside the
    ranges he may search at all (`base`, the scenario's or his profile's, (8, 2))."""
    g = mean.genes()
    half = np.array([HIS_KIND_SPEED_MPS, *[HIS_KIND_DIRECTION] * 3,
                     max(HIS_KIND_SPIN_SHARE * g[4], 1.0), *[HIS_KIND_AXIS] * 3])
    box = np.column_stack([g - half, g + half])
    base = np.asarray(base, dtype=np.float64)
    lo = np.clip(box[:, 0], base[:, 0], base[:, 1])
    hi = np.clip(box[:, 1], base[:, 0], base[:, 1])
    # A mean outside his ranges (a session of another player): the box's edge nearest it,
    # a little wide, rather than an empty box.
    thin = hi - lo < 1e-6 * np.maximum(1.0, np.abs(base).max(axis=1))
    lo[thin] = np.maximum(base[thin, 0], lo[thin] - 0.05 * (base[thin, 1] - base[thin, 0]))
    hi[thin] = np.minimum(base[thin, 1], hi[thin] + 0.05 * (base[thin, 1] - base[thin, 0]))
    return np.column_stack([lo, hi])


def term_values(kicks: list[MeasuredKick]) -> np.ndarray:
    """(n, 5) speed, launch, azimuth, spin, tilt."""
    return np.array([[k.terms.speed_mps, k.terms.launch_deg, k.terms.azimuth_deg,
                      k.terms.spin_rpm, k.terms.axis_tilt_deg] for k in kicks])


def summary(kicks: list[MeasuredKick]) -> dict[str, dict[str, float]]:
    """Mean and sample standard deviation per term (spread 0 for a single kick).

    The tilt is an angle: its mean is the circular mean and its spread the
    circular standard deviation sqrt(-2 ln R), which is the usual one for small
    spreads and does not break where -180 meets 180.
    """
    names = ("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "tilt_deg")
    if not kicks:
        return {}
    v = term_values(kicks)
    sd = v.std(axis=0, ddof=1) if len(v) > 1 else np.zeros(5)
    mean = v.mean(axis=0)
    a = np.radians(v[:, 4])
    c, s_ = np.cos(a).mean(), np.sin(a).mean()
    mean[4] = math.degrees(math.atan2(s_, c))
    r = min(1.0, math.hypot(c, s_))
    # The circular spread grows without bound as R -> 0; past 180 degrees it says
    # no more than "any direction", and a profile's tilt scatter stops there.
    sd[4] = min(180.0, math.degrees(math.sqrt(-2.0 * math.log(r)))) if r > 0 and len(v) > 1 \
        else (0.0 if len(v) == 1 else 180.0)
    return {name: {"mean": float(mean[i]), "sd": float(sd[i])} for i, name in enumerate(names)}


def calibrate(base: PlayerProfile, kicks: list[MeasuredKick], name: str | None = None
              ) -> PlayerProfile:
    """A profile whose scatter is the session's spread, and whose limits stretch to
    the fastest kick and the most spin measured."""
    if len(kicks) < 2:
        raise ValueError("a session needs at least 2 kicks to measure a spread")
    stats = summary(kicks)
    v = term_values(kicks)
    scatter = Scatter(*(stats[k]["sd"] for k in stats))
    return PlayerProfile(
        name=name or f"{base.name} (calibrated, {len(kicks)} kicks)",
        description=f"Calibrated from a session of {len(kicks)} measured kicks; limits from "
                    f"'{base.name}', stretched to the kicks measured.",
        min_speed_mps=min(base.min_speed_mps, float(v[:, 0].min())),
        max_speed_mps=max(base.max_speed_mps, float(v[:, 0].max())),
        spin_rpm=(base.spin_rpm[0], max(base.spin_rpm[1], float(v[:, 3].max()))),
        scatter=scatter,
    )
