"""Each picked frame's ball refined by the streak fit (streak.py), once per candidate:
the fit re-gates the frames twice on the same candidates, and a fit costs a few
tens of milliseconds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics.measure import streak
from physics.measure.track import Detections

# What a fit's own standard errors leave out (its model's mismatch: a lit ball's
# shading is taken as linear across it, the exposure as a box, the codec's blocks
# as independent noise), in pixels and as a share of the radius.
CENTRE_FLOOR_PX = 0.15
RADIUS_FLOOR_PX = 0.15
RADIUS_FLOOR_SHARE = 0.02


@dataclass(frozen=True)
class Refined:
    """A frame's ball in the clip's pixels, with its uncertainty."""

    uv_px: np.ndarray  # (2,)
    radius_px: float
    sd_px: float
    radius_sd_px: float


class Refiner:
    def __init__(self, det: Detections) -> None:
        self.det = det
        self.cache: dict[tuple[int, int], Refined | None] = {}

    def at(self, k: int, i: int, radius_px: float, blur_px: np.ndarray) -> Refined | None:
        """Frame k's candidate i fitted, starting from a ball of radius_px (clip px,
        the flight's prediction) blurred by blur_px; None when it does not fit."""
        key = (k, i)
        if key not in self.cache:
            self.cache[key] = self._fit(k, i, radius_px, blur_px)
        return self.cache[key]

    def _fit(self, k: int, i: int, radius_px: float, blur_px: np.ndarray) -> Refined | None:
        det = self.det
        if det.background is None or k >= len(det.crops) or i >= len(det.crops[k]):
            return None
        crop = det.crops[k][i]
        if crop is None:
            return None
        c = det.candidates[k][i]
        sx, sy = det.scale
        sxy = math.sqrt(sx * sy)
        h, w = crop.image.shape[:2]
        bg = det.background[crop.y0:crop.y0 + h, crop.x0:crop.x0 + w]
        got = streak.fit_crop(crop.image, bg, crop.x0, crop.y0, c.u_px / sx, c.v_px / sy,
                              radius_px / sxy, blur_px[0] / sx, blur_px[1] / sy,
                              light=det.light)
        if got is None:
            return None
        uv = np.array([got.u_px * sx, got.v_px * sy])
        # A fit far from its blob found something else (the background's own texture).
        if math.hypot(uv[0] - c.u_px, uv[1] - c.v_px) > max(2.0, radius_px):
            return None
        r = got.radius_px * sxy
        sd = math.hypot(got.se_px * sxy, CENTRE_FLOOR_PX)
        r_sd = math.sqrt((got.se_radius_px * sxy) ** 2 + RADIUS_FLOOR_PX ** 2
                         + (RADIUS_FLOOR_SHARE * r) ** 2)
        return Refined(uv, r, sd, r_sd)
