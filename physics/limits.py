"""Every limit a person meets, in one table: what a kick from a file or a launch
monitor may be, what a screen lets a coach or a player type or drag, and the
situation's sliders. The GUI reads its bounds from here (app/gui/panels/,
app/gui/player_view.py) and the library checks against the same rows
(physics/coaching/session.py's check_terms), so a value one screen takes is never
refused by another.

Three rows for a kick, nested (tests/test_limits.py checks): `KICK` is what the
model takes from a file (60 m/s and 3000 rpm are estimates of what no human kick
reaches, with a wide margin: they only keep typos and units mix-ups out),
`ENTERED` what a screen lets a coach or player type for a measured kick, and
`WHAT_IF` the travel of the What-if sliders, narrow enough that a drag is
fine-grained.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from physics.pitch import GOAL_AREA_DEPTH_M, PITCH_HALF_WIDTH_M, WALL_DISTANCE_M


@dataclass(frozen=True)
class Range:
    """lo-hi in `unit`; `lo_open` excludes lo (a speed must be above 0), `hi_open` hi."""

    lo: float
    hi: float
    unit: str = ""
    lo_open: bool = False
    hi_open: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo < self.hi):
            raise ValueError(f"a range needs finite lo < hi, got {self.lo}-{self.hi}")

    def contains(self, value: float) -> bool:
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return math.isfinite(value) and above and below

    def within(self, other: Range) -> bool:
        """Whether every value of this range is one of `other`'s."""
        lo = math.nextafter(self.lo, self.hi) if self.lo_open else self.lo
        hi = math.nextafter(self.hi, self.lo) if self.hi_open else self.hi
        return other.contains(lo) and other.contains(hi)

    def words(self) -> str:
        """'10-200 km/h', '-10 to 60 degrees'."""
        unit = f" {self.unit}" if self.unit else ""
        joint = " to " if self.lo < 0 else "-"
        return f"{self.lo:g}{joint}{self.hi:g}{unit}"

    def check(self, value: float, name: str) -> float:
        """value, or a ValueError naming the field and its range."""
        if not self.contains(value):
            ends = {(True, True): " (both ends out)", (True, False): " (above the least)",
                    (False, True): " (below the most)"}.get((self.lo_open, self.hi_open), "")
            raise ValueError(f"{name} must lie in {self.words()}{ends}, got {value:g}")
        return value


def span(r: Range) -> tuple[float, float]:
    """(lo, hi), as a slider or a number box takes its bounds."""
    return r.lo, r.hi


@dataclass(frozen=True)
class KickLimits:
    """A kick in the words a coach reads: speed, launch, aim (+ left), spin, its axis."""

    speed_kmh: Range
    launch_deg: Range
    aim_deg: Range
    spin_rpm: Range
    axis_tilt_deg: Range

    def within(self, other: KickLimits) -> bool:
        return all(getattr(self, f).within(getattr(other, f)) for f in self.__dataclass_fields__)


# ----------------------------------------------------------------- the model's own
# The genes of eq. (4.5) the model flies and the solvers' budgets.
# Kicks: above the fastest kick and the most spin ever measured (about 38 m/s and
# 150 rad/s in the paper's search), with room for the paper's ranges; direction and
# axis components are normalised, so only their size is bounded (squaring 1e308
# overflows to inf and the flight comes out NaN).
KICK_MAX_SPEED_MPS = 150.0
KICK_MAX_SPIN_RAD_S = 1000.0
KICK_MAX_COMPONENT = 1e6

# Solver budgets, in the CLI, the scenario and the app: 100,000 generations of the
# paper's 24 strings is about half a minute; beyond that a solve is a mistake or an
# attack (10**9 generations runs for days; a population of 10**10 asks for 596 GiB).
# Every --seed and the app's Seed: one range (numpy's default_rng takes any of them;
# the app's typed number and the atlas's settings keep to 31 bits).
MAX_SEED = 2**31 - 1
MAX_GENERATIONS = 100_000
MAX_POPULATION = 10_000
MAX_EVALUATIONS = 2_500_000
MAX_SOLVE_SECONDS = 3600.0  # a solve given an hour is a mistake: refused, the limit named

# ------------------------------------------------------------- a kick in a coach's words
# Any kick the model takes from a file or a launch monitor.
KICK = KickLimits(
    speed_kmh=Range(0.0, 216.0, "km/h", lo_open=True),  # 60 m/s
    launch_deg=Range(-90.0, 90.0, "degrees", lo_open=True, hi_open=True),
    aim_deg=Range(-90.0, 90.0, "degrees"),
    spin_rpm=Range(0.0, 3000.0, "rpm"),
    axis_tilt_deg=Range(-180.0, 180.0, "degrees"),
)
RIFLE_DEG = Range(-90.0, 90.0, "degrees")

# A measured kick typed on a screen (the coach's Measured kicks, the player's tablet).
ENTERED = KickLimits(
    speed_kmh=Range(10.0, 200.0, "km/h"),
    launch_deg=Range(-10.0, 60.0, "degrees"),
    aim_deg=Range(-45.0, 45.0, "degrees"),
    spin_rpm=Range(0.0, 3000.0, "rpm"),
    axis_tilt_deg=Range(-180.0, 180.0, "degrees"),
)

# The What-if sliders: a free kick's range, so a drag moves in small steps.
WHAT_IF = KickLimits(
    speed_kmh=Range(36.0, 150.0, "km/h"),
    launch_deg=Range(-5.0, 45.0, "degrees"),
    aim_deg=Range(-25.0, 25.0, "degrees"),
    spin_rpm=Range(0.0, 1500.0, "rpm"),
    axis_tilt_deg=Range(-180.0, 180.0, "degrees"),
)

# Where the striker touches the ball, from its centre (a 22 cm ball: 11 cm is its edge).
CONTACT_CM = Range(-11.0, 11.0, "cm")

# The situation's sliders (the scenario file may say more; a screen offers these).
WALL_DISTANCE = Range(3.0, 20.0, "m")  # law 13 asks 9.15 m; a drill may stand it nearer
WALL_DISTANCE_DEFAULT_M = WALL_DISTANCE_M
WALL_WIDTH = Range(0.5, 6.0, "m")
WALL_HEIGHT = Range(1.0, 2.6, "m")
WALL_YAW = Range(-60.0, 60.0, "degrees")
WALL_OFFSET = Range(-5.0, 5.0, "m")  # sideways along the wall
# A wall's jump: 0.45-0.48 m is a top player's countermovement jump (docs/keeper.md);
# 80 cm leaves room for a drill (an estimate).
WALL_JUMP = Range(0.0, 80.0, "cm")
BALL_X = Range(8.0, 40.0, "m")  # out from the goal line
BALL_Y = Range(-30.0, 30.0, "m")  # across the pitch
KEEPER_OFF_LINE = Range(0.0, GOAL_AREA_DEPTH_M, "m")  # no further out than the goal area
KEEPER_READS_CURVE = Range(0.0, 100.0, "%")
ALTITUDE = Range(0.0, 4000.0, "m")  # La Paz's stadium stands at 3,600 m
TEMPERATURE = Range(-10.0, 40.0, "degC")
HUMIDITY = Range(0.0, 100.0, "%")
SPIN_DECAY = Range(0.0, 60.0, "s")

# ------------------------------------------------------------------------ the atlas
ATLAS_MIN_SPACING_M = 0.1
# The attacking third outside the penalty area, touchline to touchline (x0, x1, y0, y1).
ATLAS_DEFAULT_REGION = (17.0, 35.0, -PITCH_HALF_WIDTH_M, PITCH_HALF_WIDTH_M)

# ------------------------------------------------------------------------ files
MAX_SESSION_CSV_BYTES = 1_000_000  # a session of about 1000 kicks (the app's uploads too)

# ------------------------------------------------------------------ the scenario file
# Physical ranges (docs/scenarios.md), wide enough for any pitch, ball and venue on
# Earth (and a vacuum: density and gravity may be 0), narrow enough that no flight
# overflows; by the scenario file's field name (physics/scenario.py checks them).
SCENARIO_RANGES: dict[str, Range] = {
    "ball.radius": Range(0.05, 0.5, "m"),
    "ball.mass": Range(0.05, 2.0, "kg"),
    # A mouth far wider than a real goal's 7.32 x 2.44 m is allowed: an "open goal"
    # of 400 x 200 m is how the tests catch every crossing of the goal line.
    "goal.width": Range(1.0, 1000.0, "m"),
    "goal.height": Range(0.5, 500.0, "m"),
    "goal.depth": Range(0.1, 5.0, "m"),
    "air.density": Range(0.0, 5.0, "kg/m^3"),
    "air.viscosity": Range(1e-6, 1e-3, "Pa s"),
    "gravity": Range(0.0, 30.0, "m/s^2"),
    "t_max": Range(0.0, 30.0, "s", lo_open=True),
    "spin_decay_s": Range(0.0, 1e6, "s", lo_open=True),
    "wall.width": Range(0.1, 20.0, "m"),
    "wall.thickness": Range(0.05, 2.0, "m"),
    "wall.height": Range(0.1, 4.0, "m"),
    "wall.yaw_deg": Range(-360.0, 360.0, "deg"),
}
MAX_WIND_MPS = 50.0  # per component; a severe gale is about 25 m/s
MAX_PITCH_X_M = 120.0  # the longest pitch the Laws allow
MAX_PITCH_Y_M = 45.0  # half the widest
MAX_BALL_Z_M = 5.0
MAX_COST_WEIGHT = 1e3
MAX_SEARCH_COMPONENT = 1e3  # direction and axis are normalised: only their size matters
# The integrator's step: Euler tests its stops only at step ends, so the ball must
# move well under its own diameter per step (0.14 m at 70 m/s and 2 ms, the paper's
# 1 ms doubled); at 5 ms and up the end point moves by a third of a metre and
# outcomes change (issue 10). RK4 locates its stops inside the step and is within
# 0.3 mm of a 1 ms flight at 100 ms (measured on both shipped scenarios), so 50 ms
# keeps a wide margin.
MAX_DT_S = {"euler": 0.002, "rk4": 0.05}
MIN_DT_S = 1e-5


# ------------------------------------------------------------- an observed flight
# What can be observed of a flight, within a pitch (a session file's optional columns):
# a crossing anywhere along the goal line up to 30 m high, a landing on any pitch the
# Laws allow (and 10 m behind the goal line, over the bar), a flight time up to 10 s
# (a 60 m/s kick straight up stays 12 s).
OBSERVED: dict[str, Range] = {
    "cross_y_m": Range(-MAX_PITCH_Y_M, MAX_PITCH_Y_M, "m"),
    "cross_z_m": Range(0.0, 30.0, "m"),
    "land_x_m": Range(-10.0, MAX_PITCH_X_M, "m"),
    "land_y_m": Range(-MAX_PITCH_Y_M, MAX_PITCH_Y_M, "m"),
    "flight_time_s": Range(0.05, 10.0, "s"),
}
