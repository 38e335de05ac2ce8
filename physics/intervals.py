"""Binomial intervals for a share of copies that scored (physics/chance.py's plain
Monte Carlo, physics/control_variate.py's fallback and its bounds): the Wilson score
interval (Wilson 1927), which stays inside [0, 1] and behaves at 0 and n successes."""

from __future__ import annotations

import math

Z_95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval for a binomial proportion."""
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends, not 1e-19 off
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, min(hi, 1.0)
