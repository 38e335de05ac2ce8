"""The one naming scheme and the one rounding of every CSV freekick writes (the kick
CSV, the session CSV, atlas.csv; docs/formats.md).

Names carry their unit as a suffix (`speed_kmh`, `spin_rpm`, `azimuth_deg`, `end_x_m`),
and a number is written at the resolution its unit is measured to: launch monitors
display ball speed to a tenth (0.1 km/h, 0.01 m/s), angles to 0.1 degree and spin to the rpm;
positions are kept to the millimetre, contact points and misses to the millimetre too
(0.1 cm), times to the millisecond, chances to 0.1 %. A value read back from a CSV at
this resolution is the same number, so a file written, read and written again is the
same file.
"""

from __future__ import annotations

import math

# Decimals by unit suffix; a whole number (0) is written without a decimal point.
DECIMALS_BY_SUFFIX = {"_kmh": 1, "_mps": 2, "_deg": 1, "_rpm": 0, "_cm": 1, "_m": 3, "_s": 3}
# Chances and shares (0-1) have no unit: to 0.001 (0.1 %).
UNITLESS_DECIMALS = {"p_goal": 3, "p_goal_ci95_lo": 3, "p_goal_ci95_hi": 3}
SHARE_PREFIX = "share_"
SHARE_DECIMALS = 3


def decimals_for(name: str) -> int | None:
    """How many decimals column `name` is written with (None: as it is)."""
    if name in UNITLESS_DECIMALS:
        return UNITLESS_DECIMALS[name]
    if name.startswith(SHARE_PREFIX):
        return SHARE_DECIMALS
    for suffix, decimals in DECIMALS_BY_SUFFIX.items():
        if name.endswith(suffix):
            return decimals
    return None


def rounded(name: str, value: float) -> float | int:
    """A number of column `name` at its resolution (an int for whole rpm). -0.0 is
    written as 0 (a rounded -0.04 deg is no direction at all)."""
    decimals = decimals_for(name)
    if decimals is None or not isinstance(value, (int, float)) or isinstance(value, bool):
        return value
    if not math.isfinite(value):
        return value
    if decimals == 0:
        return int(round(value))
    out = round(float(value), decimals)
    return 0.0 if out == 0 else out


def cell(name: str, value: object) -> object:
    """The CSV cell of column `name`: numbers rounded, None as an empty cell."""
    if value is None:
        return ""
    return rounded(name, value) if isinstance(value, (int, float)) else value


def kick_text(genes) -> str:
    """A kick's eight numbers as `--kick` takes them, in full (repr) precision, so the
    kick in a CSV flies again bit for bit: `freekick simulate --kick "..."`."""
    return ",".join(repr(float(g)) for g in genes)
