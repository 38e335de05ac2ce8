"""One colour scale for P(goal): atlas.png (physics/coaching/atlas.py) and the
app's squares on the grass (app/gui/scene.py) colour a spot the same."""

from __future__ import annotations

import numpy as np

# One colour map for P(goal), shared by atlas.png and the app's squares on the grass.
COLORMAP = "magma"
MIN_TOP_P_GOAL = 0.10  # the scale's top: the best spot, and never below 10 %


def color_top(p_goal) -> float:
    """The P(goal) at the top of the colour scale."""
    return max(MIN_TOP_P_GOAL, float(np.max(p_goal)) if len(p_goal) else 0.0)


def colors_for(p_goal: np.ndarray, top: float | None = None) -> np.ndarray:
    """(n, 3) uint8 colours of P(goal) on COLORMAP, 0 to `top` (default color_top):
    the same colours atlas.png draws."""
    from matplotlib import colormaps

    p = np.asarray(p_goal, dtype=np.float64)
    hi = float(top) if top else color_top(p)
    rgba = colormaps[COLORMAP](np.clip(p / hi, 0.0, 1.0))
    return np.round(255 * np.asarray(rgba)[..., :3]).astype(np.uint8).reshape(-1, 3)
