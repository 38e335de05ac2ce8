"""The coach's taps on the first frame as text: a pixel "u,v" and the goal's four
corners "u1,v1;u2,v2;u3,v3;u4,v4". The command line (`--corners`, `--ball-px`) and
the From video panel read the same text, so they read it here; each names the
field its own way (`name`), and the error says what is wrong and its limit."""

from __future__ import annotations

import math

from physics import schema
from physics.measure import MeasureError

MAX_TAP_PX = 100_000.0  # a pixel farther out than any camera's frame is a typo


def parse_pixel(text: str, name: str) -> tuple[float, float]:
    """A pixel "u,v" (finite, at most MAX_TAP_PX) or a MeasureError naming `name`."""
    parts = [x.strip() for x in text.split(",")]
    if len(parts) != 2:
        raise MeasureError(f"{name} needs a pixel as u,v; got {schema.short(text)}")
    try:
        u, v = (schema.plain_float(x) for x in parts)  # ASCII digits: not '١٠' or '1_0'
    except ValueError:
        raise MeasureError(f"{name} must be numbers, got {schema.short(text)}") from None
    if not (math.isfinite(u) and math.isfinite(v)) or max(abs(u), abs(v)) > MAX_TAP_PX:
        raise MeasureError(f"{name} must be finite pixels of at most {MAX_TAP_PX:g}, got "
                           f"{schema.short(text)}")
    return u, v


def parse_corners(text: str, name: str = "the goal corners"
                  ) -> tuple[tuple[float, float], ...]:
    """Four pixels: left post's foot, left post's top, right post's top, right post's
    foot (as the camera sees them)."""
    parts = text.split(";")
    if len(parts) != 4:
        raise MeasureError(f'{name} needs 4 pixels "u1,v1;u2,v2;u3,v3;u4,v4" (left foot, '
                           f"left top, right top, right foot); got {len(parts)}")
    return tuple(parse_pixel(p, f"{name} (corner {i + 1})") for i, p in enumerate(parts))
