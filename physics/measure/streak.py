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
    """The crop, its background and the model's residuals for (u, v, r, du, dv)."""

    def __init__(self, image: np.ndarray, background: np.ndarray, x0: int, y0: int):
        h, w = image.shape[:2]
        ys, xs = np.mgrid[0:h, 0:w]
        self.xs = (xs + x0 + 0.5).ravel()
        self.ys = (ys + y0 + 0.5).ravel()
        img = luma(image).reshape(-1, 1)
        bg = luma(background).reshape(-1, 1)
        # A pixel the sensor clipped (a sunlit white ball) says only "at least this
        # bright": it is left out, as the interior it mostly is tells little of where
        # the ball's edge lies.
        keep = img.max(axis=1) < SATURATED
        if keep.sum() < 0.5 * len(keep):
            keep[:] = True
        self.xs, self.ys, self.img, self.bg = self.xs[keep], self.ys[keep], img[keep], bg[keep]

    def model(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The fitted image and the cover, at the best colours for this geometry."""
        u, v, r, du, dv = p
        a = cover(self.xs, self.ys, u, v, r, du, dv)
        rr = max(r, 1.0)
        x, y = (self.xs - u) / rr, (self.ys - v) / rr
        rest = 1.0 - a
        # The colours by their normal equations, the three channels at once: the
        # columns (g B, o, k0, kx, ky) differ between channels only in the first.
        z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))  # the sphere's bulge
        # Brightness across the ball: a quadratic in its offsets and its bulge, enough
        # for a sunlit side and a dim one whose light stops at the terminator.
        shared = np.column_stack([rest, a, a * x, a * y, a * z])
        first = self.bg * rest[:, None]  # (n, c)
        nc = self.img.shape[1]
        m = shared.shape[1] + 1
        gram = np.empty((nc, m, m))
        gram[:, 1:, 1:] = shared.T @ shared
        cross = first.T @ shared  # (c, 4)
        gram[:, 0, 1:] = cross
        gram[:, 1:, 0] = cross
        gram[:, 0, 0] = np.einsum("nc,nc->c", first, first)
        rhs = np.empty((nc, m))
        rhs[:, 0] = np.einsum("nc,nc->c", first, self.img)
        rhs[:, 1:] = (shared.T @ self.img).T
        gram += np.eye(m)[None] * 1e-9 * np.trace(gram, axis1=1, axis2=2)[:, None, None]
        coef = np.linalg.solve(gram, rhs[..., None])[..., 0]  # (c, m)
        out = first * coef[:, 0][None, :] + shared @ coef[:, 1:].T
        return out, a

    def residuals(self, p: np.ndarray) -> np.ndarray:
        return (self.model(p)[0] - self.img).ravel()


def fit(frame: np.ndarray, background: np.ndarray, u: float, v: float, r: float,
        du: float = 0.0, dv: float = 0.0, still: bool = False) -> Streak | None:
    """The ball's streak near (u, v), radius about r, blur about (du, dv), in a frame
    against its still background (both HxWx3, the same pixels); None when no ball
    fits there. still: a ball at rest (no blur fitted)."""
    x0, y0, x1, y1 = crop_box(u, v, 1.3 * max(float(r), MIN_RADIUS_PX), du, dv, frame.shape)
    return fit_crop(frame[y0:y1, x0:x1], background[y0:y1, x0:x1], x0, y0, u, v, r, du, dv,
                    still)


def fit_crop(image: np.ndarray, background: np.ndarray, x0: int, y0: int, u: float,
             v: float, r: float, du: float = 0.0, dv: float = 0.0, still: bool = False
             ) -> Streak | None:
    """fit() on a crop whose top left pixel is (x0, y0) of the frame: None when the
    fit fails, or lands off the crop or at a size no ball of about r has."""
    from scipy.optimize import least_squares

    h, w = image.shape[:2]
    if w < 4 or h < 4 or background.shape != image.shape:
        return None
    r = max(float(r), MIN_RADIUS_PX)
    prob = _Problem(image, background, x0, y0)
    if still:
        p0 = np.array([u, v, r], dtype=np.float64)

        def fun(q: np.ndarray) -> np.ndarray:
            return prob.residuals(np.array([q[0], q[1], q[2], 0.0, 0.0]))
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
    p = res.x if not still else np.array([*res.x, 0.0, 0.0])
    if not (np.all(np.isfinite(p)) and x0 <= p[0] <= x0 + w and y0 <= p[1] <= y0 + h
            and 0.4 * r <= p[2] <= 2.5 * r and MIN_RADIUS_PX <= p[2]):
        return None
    n, k = res.fun.size, len(res.x) + 6 * prob.img.shape[1]
    s2 = float(res.fun @ res.fun) / max(n - k, 1)
    cov = np.linalg.pinv(res.jac.T @ res.jac) * s2
    se_uv = math.sqrt(max(float(np.linalg.eigvalsh(cov[:2, :2]).max()), 0.0))
    se_r = math.sqrt(max(float(cov[2, 2]), 0.0))
    _, a = prob.model(p)
    inside = a > 0.5
    if not inside.any() or not (math.isfinite(se_uv) and math.isfinite(se_r)):
        return None
    contrast = float(np.abs(prob.img[inside] - prob.bg[inside]).mean())
    return Streak(float(p[0]), float(p[1]), float(p[2]), (float(p[3]), float(p[4])), se_uv,
                  se_r, math.sqrt(s2), contrast)
