"""The ball's centre in one frame from a fitted model of what the camera saw
(issue 31), not from a thresholded blob's centroid.

Why. A threshold keeps the pixels the ball changed by more than a few noise levels:
the dimmer side of a lit ball, the thin ends of a motion-blurred streak and a ball
against a pale sky lose pixels, so the centroid moves (by pixels) and the radius
across the motion shrinks, more for a small far ball than a near one: the fitted
distance grew along the flight and the speed came out 3-5 % fast on clips made
outside the project (more with a sunlit ball).

The model. Over its exposure the ball moves along a short straight streak, from
centre - d/2 to centre + d/2 (d: the blur, a fitted unknown), so a pixel's share of
the exposure the ball covers it is an analytic chord of a disc of radius r along
that segment (its edge a one-pixel ramp, the pixel's area). The pixel's colour is

    I = (g B + o)(1 - a) + a (k0 + kx X + ky Y)

per colour channel: B the still background (the clip's first frame with the ball's
spot from its late frames), g and o a gain and offset (the exposure's flicker, the
codec's drift), and a ball whose colour may shade linearly across it (X, Y: the
offset from its centre in radii; a sun from one side). For a given centre, radius
and streak the colours are a linear least-squares solve (variable projection), so
the nonlinear fit has five unknowns. A box or a triangular exposure both give a
symmetric streak, whose midpoint is the ball at mid-exposure: the fit's time.

Its uncertainty is the fit's own (the Jacobian and the residuals' scatter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# The crop's margin round the streak, in radii and pixels: enough background on every
# side for the gain and offset, and for the edge ramp.
MARGIN_RADII = 0.6
MARGIN_PX = 4
MAX_CROP_PX = 160  # a side of the crop at most (a ball of 60 px radius, blurred)
MIN_RADIUS_PX = 1.0
MAX_NFEV = 40
SATURATED = 250  # grey levels
BIG_RESIDUAL = 1e3  # grey levels
MAX_STEPS = 24  # instants along a streak for its shading (a wild trial step: no more)


@dataclass(frozen=True)
class Streak:
    """One frame's ball: its centre at mid-exposure, radius and blur, in pixels."""

    u_px: float
    v_px: float
    radius_px: float
    blur_px: tuple[float, float]  # the streak's vector, end to end
    se_px: float  # the centre's standard error (the larger axis)
    se_radius_px: float
    rms: float  # the residual's RMS, grey levels
    contrast: float  # the ball's mean difference from the background, grey levels
    rim_contrast: float = math.inf  # its weakest edge against the background (rim_contrast)
    light: tuple[float, float, float] | None = None  # toward the light (camera frame)


def cover(xs: np.ndarray, ys: np.ndarray, u: float, v: float, r: float, du: float,
          dv: float) -> np.ndarray:
    """The share of the exposure each pixel centre (xs, ys) lies inside the ball (its
    edge a one-pixel ramp), the ball moving uniformly from (u, v) - d/2 to + d/2."""
    length = math.hypot(du, dv)
    big_r = r + 0.5
    if length < 1e-3:
        return np.clip(big_r - np.hypot(xs - u, ys - v), 0.0, 1.0)
    ex, ey = du / length, dv / length
    rx, ry = xs - (u - du / 2), ys - (v - dv / 2)
    along = rx * ex + ry * ey  # from the streak's start
    b = np.abs(rx * ey - ry * ex)  # across it
    return (_q(along, b, big_r) - _q(along - length, b, big_r)) / length


def _q(tau: np.ndarray, b: np.ndarray, big_r: float) -> np.ndarray:
    """The antiderivative, along tau, of clip(R - sqrt(b^2 + tau^2), 0, 1): odd in tau."""
    t = np.abs(tau)
    b2 = b * b
    t0 = np.sqrt(np.clip(big_r**2 - b2, 0.0, None))  # where the ramp reaches 0
    inner = big_r - 1.0
    t1 = np.sqrt(np.clip(inner**2 - b2, 0.0, None)) * (b < inner)  # where it reaches 1
    tc = np.minimum(t, t0)
    ramp = (tc > t1)
    lo = np.where(ramp, t1, 0.0)
    hi = np.where(ramp, tc, 0.0)
    part = np.where(ramp, big_r * (hi - lo) - (_s(hi, b) - _s(lo, b)), 0.0)
    return np.sign(tau) * (np.minimum(tc, t1) + part)


def _s(t: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The antiderivative of sqrt(b^2 + t^2)."""
    root = np.sqrt(b * b + t * t)
    with np.errstate(divide="ignore", invalid="ignore"):
        log = np.where(b > 1e-12, b * b * np.arcsinh(t / np.where(b > 1e-12, b, 1.0)), 0.0)
    return 0.5 * (t * root + log)


def crop_box(u: float, v: float, r: float, du: float, dv: float, shape) -> tuple[int, int,
                                                                                   int, int]:
    """(x0, y0, x1, y1) of the crop round a streak, inside a frame of this shape."""
    pad = r * (1 + MARGIN_RADII) + MARGIN_PX
    half_u = min(abs(du) / 2 + pad, MAX_CROP_PX / 2)
    half_v = min(abs(dv) / 2 + pad, MAX_CROP_PX / 2)
    h, w = shape[:2]
    return (max(0, int(math.floor(u - half_u))), max(0, int(math.floor(v - half_v))),
            min(w, int(math.ceil(u + half_u))), min(h, int(math.ceil(v + half_v))))


def luma(image: np.ndarray) -> np.ndarray:
    """BT.601's luma of a BGR image (float). A phone's H.264 keeps colour at half the
    resolution (4:2:0), and its decoding shifts colour edges by up to half a pixel
    against the brightness's: fitted on the three colours, the ball's centre moved a
    quarter of a pixel toward its dim side on the outside clips; on luma it does not."""
    img = image.astype(np.float64)
    if img.ndim == 2:
        return img
    return img @ np.array([0.114, 0.587, 0.299])


class _Problem:
    """The crop, its background and the model's residuals for (u, v, r, du, dv), or
    for (u, v, r, lx, ly) when the light is fitted (a ball at rest)."""

    def __init__(self, image: np.ndarray, background: np.ndarray, x0: int, y0: int,
                 light: tuple[float, float, float] | None = None):
        h, w = image.shape[:2]
        ys, xs = np.mgrid[0:h, 0:w]
        xs = (xs + x0 + 0.5).ravel()
        ys = (ys + y0 + 0.5).ravel()
        img = luma(image).ravel()
        bg = luma(background).ravel()
        # A pixel the sensor clipped (a sunlit white ball) says only "at least this
        # bright": it is left out, as the interior it mostly is tells little of where
        # the ball's edge lies.
        keep = img < SATURATED
        if keep.sum() < 0.5 * len(keep):
            keep[:] = True
        self.xs, self.ys, self.img, self.bg = xs[keep], ys[keep], img[keep], bg[keep]
        self.light = None if light is None else np.asarray(light, dtype=np.float64)

    def model(self, p: np.ndarray, light: np.ndarray | None = None,
              still: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The fitted image and the cover, at the best brightnesses for this geometry."""
        u, v, r = p[:3]
        du, dv = (0.0, 0.0) if still else (p[3], p[4])
        a = cover(self.xs, self.ys, u, v, r, du, dv)
        light = self.light if light is None else light
        rest = 1.0 - a
        if light is not None:
            # A lit sphere: ambient light, and the sun's on the side facing it, none
            # past the terminator (where a linear shading would fit the dim side's
            # edge too wide and pull the centre toward it); blurred, the shading is
            # averaged over instants along the streak, a few per radius moved.
            cols = np.column_stack([self.bg * rest, rest, a,
                                    _lit(self.xs, self.ys, u, v, max(r, 1.0), du, dv, light)])
        else:
            x, y = _offsets(self.xs, self.ys, u, v, max(r, 1.0), du, dv)
            z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))  # the sphere's bulge
            cols = np.column_stack([self.bg * rest, rest, a, a * x, a * y, a * z])
        coef, *_ = np.linalg.lstsq(cols, self.img, rcond=None)
        self.last = (cols, coef, a)
        return cols @ coef, a

    def rim_contrast(self) -> float:
        """How far the ball's edge stands from the background where it stands least:
        the 10th percentile, over the edge's pixels, of the fitted ball's brightness
        against the fitted background's (grey levels). A shaded side as dark as the
        grass leaves that part of the outline unseen."""
        cols, coef, a = self.last
        edge = (a > 0.2) & (a < 0.8)
        if edge.sum() < 4:
            return 0.0
        ball = cols[edge, 2:] @ coef[2:] / a[edge]
        rest = 1.0 - a[edge]
        back = cols[edge, :2] @ coef[:2] / rest
        return float(np.percentile(np.abs(ball - back), 10))

    def residuals(self, p: np.ndarray) -> np.ndarray:
        if not self.sane(p):
            return np.full_like(self.img, BIG_RESIDUAL)
        return self.model(p)[0] - self.img

    def sane(self, p: np.ndarray) -> bool:
        """A trial step of the fit that is no ball near the crop (it may wander):
        answered with a large residual, not computed."""
        span = 4.0 * (np.ptp(self.xs) + np.ptp(self.ys) + 1.0)
        return bool(np.all(np.isfinite(p)) and 0.3 < p[2] < span
                    and np.all(np.abs(p[3:5]) < span))

    def residuals_lit(self, q: np.ndarray) -> np.ndarray:
        """A ball at rest, the light's direction fitted with it: q = (u, v, r, lx, ly)."""
        if not (np.all(np.isfinite(q)) and self.sane(np.array([*q[:3], 0.0, 0.0]))):
            return np.full_like(self.img, BIG_RESIDUAL)
        return self.model(q[:3], light_of(q[3], q[4]), still=True)[0] - self.img


def _lit(xs, ys, u, v, r, du, dv, light: np.ndarray) -> np.ndarray:
    """The exposure's mean of a pixel's cover times the sunlit shading max(0, n.l)."""
    steps = min(MAX_STEPS, max(1, int(math.ceil(4.0 * math.hypot(du, dv) / r))))
    out = np.zeros_like(xs)
    for s in (np.arange(steps) + 0.5) / steps - 0.5 if steps > 1 else (0.0,):
        cu, cv = u + s * du, v + s * dv
        x, y = (xs - cu) / r, (ys - cv) / r
        z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))
        edge = np.clip(r + 0.5 - r * np.sqrt(x * x + y * y), 0.0, 1.0)
        out += edge * np.clip(x * light[0] + y * light[1] - z * light[2], 0.0, None)
    return out / steps


def light_of(lx: float, ly: float) -> np.ndarray:
    """The unit vector toward the light, in the camera's frame (x right, y down, z
    forward), from its two across components: on the camera's side of the ball."""
    n = math.hypot(lx, ly)
    if n > 0.999:
        lx, ly, n = lx * 0.999 / n, ly * 0.999 / n, 0.999
    return np.array([lx, ly, -math.sqrt(1.0 - n * n)])


def _offsets(xs, ys, u, v, r, du, dv) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's offset, in radii, from the nearest point of the streak's segment
    (the ball's centre over the exposure): a blurred ball shades as a capsule."""
    length2 = du * du + dv * dv
    if length2 < 1e-6:
        return (xs - u) / r, (ys - v) / r
    sx, sy = u - du / 2, v - dv / 2
    t = np.clip(((xs - sx) * du + (ys - sy) * dv) / length2, 0.0, 1.0)
    return (xs - sx - t * du) / r, (ys - sy - t * dv) / r


def fit(frame: np.ndarray, background: np.ndarray, u: float, v: float, r: float,
        du: float = 0.0, dv: float = 0.0, still: bool = False,
        light: tuple[float, float, float] | None = None) -> Streak | None:
    """The ball's streak near (u, v), radius about r, blur about (du, dv), in a frame
    against its still background (both HxWx3, the same pixels); None when no ball
    fits there. still: a ball at rest (no blur fitted)."""
    x0, y0, x1, y1 = crop_box(u, v, 1.3 * max(float(r), MIN_RADIUS_PX), du, dv, frame.shape)
    return fit_crop(frame[y0:y1, x0:x1], background[y0:y1, x0:x1], x0, y0, u, v, r, du, dv,
                    still, light)


def fit_crop(image: np.ndarray, background: np.ndarray, x0: int, y0: int, u: float,
             v: float, r: float, du: float = 0.0, dv: float = 0.0, still: bool = False,
             light: tuple[float, float, float] | None = None) -> Streak | None:
    """fit() on a crop whose top left pixel is (x0, y0) of the frame: None when the
    fit fails, or lands off the crop or at a size no ball of about r has. A ball at
    rest (still) has the light's direction fitted with it (Streak.light); a ball in
    flight is shaded by the light given, or linearly when none is."""
    from scipy.optimize import least_squares

    h, w = image.shape[:2]
    if w < 4 or h < 4 or background.shape != image.shape:
        return None
    r = max(float(r), MIN_RADIUS_PX)
    prob = _Problem(image, background, x0, y0, None if still else light)
    if still:
        # The light starts from the upper left, toward the camera: a start, not a guess
        # the fit keeps (a flat-lit ball leaves it anywhere, its shading then nil).
        p0 = np.array([u, v, r, -0.4, -0.4], dtype=np.float64)
        fun = prob.residuals_lit
    else:
        # A blur of exactly none has no slope in its direction: start off it.
        p0 = np.array([u, v, r, du if abs(du) > 0.1 else 0.3, dv if abs(dv) > 0.1 else 0.3])
        fun = prob.residuals
    try:
        # Levenberg-Marquardt without bounds: a third of the evaluations of a bounded
        # trust region here; a result off the crop is refused below instead.
        res = least_squares(fun, p0, diff_step=1e-3, method="lm", max_nfev=MAX_NFEV,
                            xtol=1e-5, ftol=1e-6)
    except (ValueError, np.linalg.LinAlgError):
        return None
    p = res.x if not still else np.array([*res.x[:3], 0.0, 0.0])
    if not (np.all(np.isfinite(p)) and x0 <= p[0] <= x0 + w and y0 <= p[1] <= y0 + h
            and 0.4 * r <= p[2] <= 2.5 * r and MIN_RADIUS_PX <= p[2]):
        return None
    n, k = res.fun.size, len(res.x) + 6  # and the brightnesses
    s2 = float(res.fun @ res.fun) / max(n - k, 1)
    cov = np.linalg.pinv(res.jac.T @ res.jac) * s2
    se_uv = math.sqrt(max(float(np.linalg.eigvalsh(cov[:2, :2]).max()), 0.0))
    se_r = math.sqrt(max(float(cov[2, 2]), 0.0))
    _, a = prob.model(p, light_of(*res.x[3:5]) if still else None, still)
    inside = a > 0.5
    if not inside.any() or not (math.isfinite(se_uv) and math.isfinite(se_r)):
        return None
    contrast = float(np.abs(prob.img[inside] - prob.bg[inside]).mean())
    rim = prob.rim_contrast()
    lit = tuple(float(c) for c in light_of(*res.x[3:5])) if still else light
    return Streak(float(p[0]), float(p[1]), float(p[2]), (float(p[3]), float(p[4])), se_uv,
                  se_r, math.sqrt(s2), contrast, rim_contrast=rim, light=lit)
