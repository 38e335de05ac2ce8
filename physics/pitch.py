"""Analysts' pitch coordinates: a spot in freekick's frame (x_m out from the goal line,
y_m across from the goal's centre, + to the kicker's right) said in the conventions
event data is joined on (docs/formats.md), attacking the goal freekick's frame has:

    metres     freekick's own frame, x_m, y_m
    uefa       metres on a 105 x 68 pitch, origin at the corner on the attacker's right
               behind him (mplsoccer's 'uefa'): x along the pitch towards the goal, y
               up towards the attacker's left
    statsbomb  StatsBomb's 120 x 80 yards: attacking towards x = 120, y = 0 the
               attacker's left touchline (y grows downwards in their drawings); a unit
               is a yard (0.9144 m), as assets/realism's shots were converted
    opta       Opta's 0-100 x 0-100, shares of the pitch: attacking towards x = 100,
               y = 100 the attacker's left touchline; shares of a 105 x 68 m pitch

Opta's shares depend on the pitch's real size, which its data does not carry: a 105 x
68 m pitch is assumed (UEFA's recommended size). StatsBomb's yards are the same on
every pitch; its drawings stretch the boxes slightly (mplsoccer's Standardizer does
that finer mapping between drawings).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

# numpy is imported where a conversion needs it: the command line reads these
# constants (and COORDS) before it knows whether any array is coming.

# ----------------------------------------------------------------- the Laws of the Game
# IFAB, Laws of the Game 2024/25: Law 1 (the field of play), Law 13 (free kicks).
# Every file that draws, places or judges by the pitch reads these.
PITCH_LENGTH_M = 105.0  # Law 1 allows 90-120 m; UEFA's recommended size
PITCH_WIDTH_M = 68.0  # Law 1 allows 45-90 m; UEFA's recommended size
PITCH_HALF_WIDTH_M = PITCH_WIDTH_M / 2.0
HALFWAY_M = PITCH_LENGTH_M / 2.0  # the halfway line, out from the goal line
GOAL_WIDTH_M = 7.32  # between the posts' inside edges (8 yards)
GOAL_HALF_WIDTH_M = GOAL_WIDTH_M / 2.0
GOAL_HEIGHT_M = 2.44  # the crossbar's underside (8 feet)
GOAL_AREA_DEPTH_M = 5.5
GOAL_AREA_HALF_WIDTH_M = GOAL_HALF_WIDTH_M + 5.5  # 5.5 m beyond each post
PENALTY_AREA_DEPTH_M = 16.5
PENALTY_AREA_HALF_WIDTH_M = GOAL_HALF_WIDTH_M + 16.5  # 20.16 m
PENALTY_MARK_M = 11.0
CIRCLE_RADIUS_M = 9.15  # the centre circle and the penalty arc
WALL_DISTANCE_M = 9.15  # Law 13: defenders stand 9.15 m (10 yards) from the ball

YARD_M = 0.9144
# name: (length and width in its units, metres per unit along and across, y grows
# towards the attacker's left)
CONVENTIONS: dict[str, tuple[float, float, float, float, bool] | None] = {
    "metres": None,
    "uefa": (PITCH_LENGTH_M, PITCH_WIDTH_M, 1.0, 1.0, True),
    "statsbomb": (120.0, 80.0, YARD_M, YARD_M, False),
    "opta": (100.0, 100.0, PITCH_LENGTH_M / 100.0, PITCH_WIDTH_M / 100.0, True),
}
COORDS = tuple(CONVENTIONS)


def column_names(coords: str) -> tuple[str, str]:
    """The two spot columns of a CSV in these coordinates (unit-suffixed in metres)."""
    if coords == "metres":
        return "x_m", "y_m"
    if coords == "uefa":
        return "uefa_x_m", "uefa_y_m"
    return f"{coords}_x", f"{coords}_y"


def _convention(coords: str):
    if coords not in CONVENTIONS:
        raise ValueError(f"unknown coordinates {coords!r} (known: {', '.join(COORDS)})")
    return CONVENTIONS[coords]


def from_metres(x_m, y_m, coords: str) -> tuple[np.ndarray, np.ndarray]:
    """freekick's (x out from the goal line, y across, + the kicker's right) to `coords`."""
    import numpy as np

    x = np.asarray(x_m, dtype=np.float64)
    y = np.asarray(y_m, dtype=np.float64)
    c = _convention(coords)
    if c is None:
        return x, y
    length, width, along_m, across_m, y_to_left = c
    across = y / across_m  # units to the attacker's right of the middle
    return length - x / along_m, width / 2 + (-across if y_to_left else across)


def to_metres(a, b, coords: str) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of from_metres."""
    import numpy as np

    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c = _convention(coords)
    if c is None:
        return a, b
    length, width, along_m, across_m, y_to_left = c
    across = (b - width / 2) * (-1.0 if y_to_left else 1.0)
    return (length - a) * along_m, across * across_m
