"""The kick from the tracked ball: least squares on the reprojected flight of the
model itself, with standard errors from the Jacobian.

Unknowns (13). The kick: speed, launch, azimuth (physics/launch.py's terms), the
spin as its backspin and sidespin parts (so that a knuckle ball with no spin has
no undefined axis: rate = hypot, tilt = atan2(side, back); rifle spin is taken as
none, since one strike cannot give it, physics/kick.py), and the strike's time in
the clip. The camera: its pose and focal length (camera.py), fitted again here
with the track, since five taps alone leave the focal length loose (a dolly zoom
barely changes them).

Residuals, each in units of its uncertainty: every tracked frame (the model's
ball at that frame's time, projected, minus the blob's centroid; a frame's time
is the middle of its exposure, each row shifted by the rolling shutter's
readout when it is known), the five taps (the ball's from its blob at rest), and
the ball's apparent radius at rest (its distance from the camera).

As in physics/coaching/ball_fit.py, the flight is the model's with the wall and the
keeper taken away and the ball flown 100 m up (the air is the same at every
height) so that no grass or frame ends it before the goal line. Frames after the
fitted flight reaches the goal line, or meets the grass, are not used. The fit is
made twice: first robustly on the track followed by track.py, then on every
frame's candidate nearest the fitted flight (the model as the gate).

Standard errors: (J^T J)^-1 with J the Jacobian of the weighted residuals,
scaled by the reduced chi-square when the residuals scatter more than assumed;
derived figures (spin rate, tilt, the bend) through their gradients.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from physics import launch
from physics.core import layout as L
from physics.flight import simulate_params
from physics.kick import Kick, LaunchTerms
from physics.measure import MeasureError, Stopped
from physics.measure.camera import (
    MAX_TAP_RESIDUAL_PX,
    TAP_SD_PX,
    Camera,
    CameraFit,
    Taps,
    goal_corners_m,
    project_params,
    solve_camera,
)
from physics.measure.refine import Refiner
from physics.measure.render import POST_THICKNESS_M
from physics.measure.track import Detections, Track, detect, follow, pick, probe
from physics.scenario import Scenario

KICK_NAMES = ("speed_mps", "launch_deg", "azimuth_deg", "backspin_rpm", "sidespin_rpm",
              "strike_s")
N_KICK = len(KICK_NAMES)
N_CAMERA = 7
SIZE_SCALE_RANGE = 0.2  # the blobs' ln scale against the ball's size (see residuals)
SIZE_OFFSET_SD_PX = 0.3  # their offset's prior (see residuals)
SIZE_OFFSET_RANGE_PX = 2.0
# A blob's centroid against the ball's centre: about a pixel (blur, noise, the
# codec); the chi-square scales it up when the clip is worse.
TRACK_SD_PX = 1.0
REST_SD_PX = 1.0  # the ball's blob at rest
RADIUS_SD_PX = 0.4  # its radius from its area
# The ball's size in flight tells how far it is (the depth a camera behind the
# ball sees least): its blob's radius across the motion, measured to about 1.5 %
# and 0.2 px (tests/test_measure.py renders it); a blob off its model's size by
# more than SIZE_GATE_SIGMAS is a ball in front of a post or the net, not used.
SIZE_SD_FRACTION = 0.015
SIZE_SD_FLOOR_PX = 0.2
SIZE_GATE_SIGMAS = 4.0
MIN_TRACK_POINTS = 8
# The tracker's largest errors on the outside renders (benchmarks/measure_outside.py:
# blur, noise, codec, ball size and light varied in turn; docs/measure.md: 3.2 % at
# worst, H.264 at CRF 33 and the shaded balls below aside), said with every
# measurement as what its standard errors do not hold.
SYSTEMATIC_SPEED_SHARE = 0.03
SYSTEMATIC_ANGLE_DEG = 0.3
SMALL_BALL_PX = 3.0  # a ball's radius under this at the track's end is poorly sized
SMALL_BALL_SPEED_SHARE = 0.03
# A ball at rest whose weakest edge stands this few grey levels off the grass
# (streak.rim_contrast): a strong sun from the side, its shadowed half as dark as the
# grass (rim contrast 1-5), or a dull grey ball (25), read up to 9 % off on the outside
# renders; the phone's sunlit white ball stands 55-60 off, a flat-lit one 140.
LOW_RIM_CONTRAST = 30.0
LOW_RIM_SPEED_SHARE = 0.10
# A spin less sure than this is "not measurable": it cannot tell a driven kick's few
# hundred rpm from none, nor a curler's from a driven kick's.
MAX_SPIN_SE_RPM = 150.0
MAX_RHO = 0.9  # the residuals' autocorrelation counted at most (correlation_factor)
# The kick's search box: anything a foot can give a ball, and a little more.
SPEED_RANGE_MPS = (5.0, 50.0)
LAUNCH_RANGE_DEG = (-10.0, 60.0)
AZIMUTH_RANGE_DEG = (-60.0, 60.0)
SPIN_RANGE_RPM = 1500.0
LIFT_M = 100.0
T_MAX_S = 4.0
# Frames whose centroid lies further than this from the first fit's flight (in
# robust standard deviations, and at least GATE_MIN_PX) are not the ball.
GATE_SIGMAS = 5.0
GATE_MIN_PX = 4.0
FRAME_MARGIN_PX = 2.0  # a ball this close to the goal frame's image is not used
# A fit is judged before it is shown (issue 30: a clip of repeated frames "measured"
# 180 km/h pinned at the speed's bound, 97.5 px off, a 156.7 degree lens, "give or
# take 2381 km/h"). Refused: the track further from the fitted flight than the taps
# may be from the camera's (MAX_TAP_RESIDUAL_PX, 8 px; the synthetic clips fit to
# about a pixel); a field of view no phone has; a kick term at its search box's
# edge (the fit wanted more); a speed less sure than a quarter of itself.
MAX_FIT_RESIDUAL_PX = 8.0
HFOV_RANGE_DEG = (4.0, 125.0)
EDGE_SHARE = 1e-4  # within this share of the box's span from an end: at the edge
MAX_SPEED_SE_SHARE = 0.25
# Repeated frames: a clip re-timed to a higher rate shows each frame several times,
# so the ball stands still between frames while it flies. A step of the followed
# track shorter than REPEAT_PX is a repeat; more than MAX_REPEAT_SHARE of them and
# the clip is refused, its true rate estimated.
REPEAT_PX = 0.05
MAX_REPEAT_SHARE = 0.3
# The coarse grid the fit starts from (spinless kicks): the least squares walks
# from the best of them, so a step of a fifth of each range is enough.
START_SPEEDS_MPS = (16.0, 22.0, 28.0, 34.0)
START_LAUNCHES_DEG = tuple(np.arange(0.0, 36.0, 5.0))
START_AZIMUTHS_DEG = tuple(np.arange(-30.0, 31.0, 5.0))


@dataclass(frozen=True)
class Measurement:
    """A kick measured from a clip: launch-monitor terms with standard errors."""

    terms: LaunchTerms
    se: dict[str, float]  # standard errors of speed_mps ... tilt_deg, bend_left_m, strike_s
    bend_left_m: float  # the curve at the goal line: off the launch's line, + to the left
    cross_yz_m: tuple[float, float]  # where the fitted flight crosses the goal line
    strike_s: float  # the strike's time in the clip
    track_t_s: np.ndarray  # the frames used: their times in the clip
    track_px: np.ndarray  # (n, 2) the ball's pixels in them
    frames_used: int
    frames_total: int
    residual_px: float  # RMS distance of the used frames from the fitted flight
    camera: Camera
    tap_residual_px: float
    fps: float
    notes: tuple[str, ...] = field(default_factory=tuple)
    # What the standard errors cannot hold (the tracker's own bias on clips it was not
    # tuned on), in words: limits_of.
    limits: tuple[str, ...] = field(default_factory=tuple)

    @property
    def speed_kmh(self) -> float:
        return self.terms.speed_mps * 3.6

    @property
    def spin_measurable(self) -> bool:
        """Whether the flight tells the spin to within MAX_SPIN_SE_RPM: spin shows only
        through the bend and the dip it adds, and a flight that barely bends, seen
        from behind, leaves it with the speed and the launch to explain."""
        return self.se["spin_rpm"] <= MAX_SPIN_SE_RPM

    def spin_words(self) -> str:
        t, se = self.terms, self.se
        if not self.spin_measurable:
            return (f"spin not measurable from this clip (give or take {se['spin_rpm']:.0f} "
                    f"rpm: the flight bends {abs(self.bend_left_m):.1f} m, too little to "
                    "tell it)")
        spin = f"spin {t.spin_rpm:.0f} rpm (give or take {se['spin_rpm']:.0f}"
        if t.spin_rpm > 2.0 * se["spin_rpm"]:
            return spin + f"), axis tilted {t.axis_tilt_deg:+.0f} degrees"
        return spin + ": next to none, a knuckle ball)"

    def words(self) -> str:
        """The kick in a coach's words, with its uncertainty."""
        t, se = self.terms, self.se
        side = "left" if t.azimuth_deg >= 0 else "right"
        bend = "left" if self.bend_left_m >= 0 else "right"
        return (f"about {self.speed_kmh:.0f} km/h, give or take {3.6 * se['speed_mps']:.0f}; "
                f"launched {t.launch_deg:.0f} degrees up (give or take "
                f"{se['launch_deg']:.1f}), {abs(t.azimuth_deg):.1f} degrees {side} of the "
                f"target line (give or take "
                f"{se['azimuth_deg']:.1f}); {self.spin_words()}; it bent "
                f"{abs(self.bend_left_m):.1f} m to the {bend} by the goal line")

    def to_json(self) -> dict:
        t = self.terms
        return {
            "speed_kmh": self.speed_kmh, "speed_mps": t.speed_mps, "launch_deg": t.launch_deg,
            "azimuth_deg": t.azimuth_deg, "spin_rpm": t.spin_rpm,
            "axis_tilt_deg": t.axis_tilt_deg, "rifle_deg": t.rifle_deg,
            "bend_left_m": self.bend_left_m, "cross_y_m": self.cross_yz_m[0],
            "cross_z_m": self.cross_yz_m[1],
            "standard_errors": {**self.se, "speed_kmh": 3.6 * self.se["speed_mps"]},
            "strike_s": self.strike_s,
            "track": [{"t_s": float(ts), "u_px": float(u), "v_px": float(v)}
                      for ts, (u, v) in zip(self.track_t_s, self.track_px, strict=True)],
            "frames_used": self.frames_used, "frames_total": self.frames_total,
            "fps": self.fps, "residual_px": self.residual_px,
            "tap_residual_px": self.tap_residual_px,
            "camera": {"focal_px": self.camera.focal_px, "hfov_deg": self.camera.hfov_deg,
                       "position_m": [float(v) for v in self.camera.position_m],
                       "width_px": self.camera.width_px, "height_px": self.camera.height_px},
            "spin_measurable": self.spin_measurable, "limits": list(self.limits),
            "words": self.words(), "notes": list(self.notes),
        }


def terms_of(x: np.ndarray) -> np.ndarray:
    """The six launch-monitor terms (rifle 0) of the kick's fitted unknowns."""
    spin = math.hypot(x[3], x[4])
    tilt = math.degrees(math.atan2(x[4], x[3])) if spin > 0 else 0.0
    return np.array([x[0], x[1], x[2], spin, tilt, 0.0])


class FlightModel:
    """The model's flight of a kick, lifted clear of the grass, as positions at any
    time after the strike (cubic Hermite between the integrator's steps)."""

    def __init__(self, scenario: Scenario) -> None:
        s = scenario.replace(wall=None, keeper=None)
        self.ball_m = np.asarray(s.ball_position_m, dtype=np.float64)
        self.target_m = np.asarray(s.target_m, dtype=np.float64)
        self.radius_m = s.ball_radius_m
        p = s.params()
        p[L.T_MAX] = T_MAX_S
        p[L.STOP_AT_LINE] = 0.0
        p[L.BALL_Z] += LIFT_M
        p[L.TARGET_Z] += LIFT_M
        p[L.GOAL_WIDTH] = 2.0 * (2.0 * LIFT_M + 100.0)  # any crossing is "in"
        p[L.GOAL_HEIGHT] = 4.0 * LIFT_M
        self.p = p
        self._cache: dict[tuple, tuple] = {}
        self._last_key: tuple | None = None
        self._last_positions = np.empty((0, 3))

    def kick(self, x_kick: np.ndarray) -> Kick:
        genes = launch.genes_from_terms(terms_of(x_kick)[None, :], self.ball_m,
                                        self.target_m)[0]
        return Kick.from_genes(genes)

    def flight(self, x_kick: np.ndarray):
        """(times, positions, velocities) of the flight to the goal line, real height."""
        key = tuple(float(v) for v in x_kick[:5])
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        f = simulate_params(self.p, self.kick(x_kick))
        r = f.positions_m.copy()
        r[:, 2] -= LIFT_M
        out = (f.times_s, r, f.velocities_mps)
        if len(self._cache) > 256:
            self._cache.clear()
        self._cache[key] = out
        return out

    def positions(self, x_kick: np.ndarray, t_clip: np.ndarray) -> np.ndarray:
        """The ball's centre at clip times (at rest before the strike; past the goal
        line, on along its last velocity: such frames are dropped, but the fit's
        residuals stay smooth)."""
        t_clip = np.asarray(t_clip, dtype=np.float64)
        # A fit's Jacobian moves the camera's unknowns with the kick's held: the same
        # positions again, kept.
        key = (tuple(float(v) for v in x_kick), t_clip.tobytes())
        if key == self._last_key:
            return self._last_positions
        out = self._positions(x_kick, t_clip)
        self._last_key, self._last_positions = key, out
        return out

    def _positions(self, x_kick: np.ndarray, t_clip: np.ndarray) -> np.ndarray:
        times, r, v = self.flight(x_kick)
        tf = t_clip - x_kick[5]
        out = np.repeat(self.ball_m[None, :], len(tf), axis=0)
        t_end = times[-1]
        inside = (tf > 0) & (tf <= t_end)
        if inside.any():
            tt = tf[inside]
            i = np.clip(np.searchsorted(times, tt) - 1, 0, len(times) - 2)
            h = times[i + 1] - times[i]
            s = (tt - times[i]) / np.where(h > 0, h, 1.0)
            s = s[:, None]
            h = h[:, None]
            h00 = 2 * s**3 - 3 * s**2 + 1
            h10 = s**3 - 2 * s**2 + s
            h01 = -2 * s**3 + 3 * s**2
            h11 = s**3 - s**2
            out[inside] = h00 * r[i] + h10 * h * v[i] + h01 * r[i + 1] + h11 * h * v[i + 1]
        after = tf > t_end
        if after.any():
            out[after] = r[-1] + (tf[after] - t_end)[:, None] * v[-1]
        return out

    def end(self, x_kick: np.ndarray) -> tuple[float, np.ndarray, float]:
        """(clip time at the goal line, the crossing point, the first time the ball
        would meet the grass before it, or inf)."""
        times, r, _ = self.flight(x_kick)
        low = np.nonzero((r[:, 2] < self.radius_m - 1e-6) & (times > 0))[0]
        grass = float(times[low[0]]) + x_kick[5] if len(low) else math.inf
        return float(times[-1]) + x_kick[5], r[-1], grass

    def bend_left_m(self, x_kick: np.ndarray) -> float:
        """How far the flight crosses the goal line off the straight line of its launch
        direction, + to the kicker's left (-y)."""
        times, r, v = self.flight(x_kick)
        x0, y0 = self.ball_m[:2]
        vx, vy = v[0, 0], v[0, 1]
        if vx >= 0:
            return 0.0
        y_line = y0 + (0.0 - x0) * vy / vx
        return -(float(r[-1, 1]) - y_line)


@dataclass(frozen=True)
class Observations:
    """What the fit matches: the track, the taps and the ball at rest."""

    frames: np.ndarray
    uv_px: np.ndarray
    radius_px: np.ndarray  # nan: not used
    fps: float
    height_px: int
    readout_s: float
    world_taps_m: np.ndarray  # (5, 3): the corners and the ball
    taps_px: np.ndarray  # (5, 2)
    tap_sd_px: np.ndarray  # (5,)
    rest_radius_px: float
    centre_px: tuple[float, float]
    # Each frame's centre's and radius's uncertainty (px): the streak fit's own, with a
    # floor (streak.py); a centroid's TRACK_SD_PX and radius_sd when it was not fitted.
    sd_px: np.ndarray | None = None
    radius_sd_px: np.ndarray | None = None

    def track_sd(self) -> np.ndarray:
        return np.full(len(self.frames), TRACK_SD_PX) if self.sd_px is None else self.sd_px

    def size_sd(self) -> np.ndarray:
        if self.radius_sd_px is not None:
            return self.radius_sd_px
        return radius_sd(np.where(np.isfinite(self.radius_px), self.radius_px, 1.0))

    def times(self) -> np.ndarray:
        return self.frames / self.fps + (self.uv_px[:, 1] / self.height_px - 0.5) \
            * self.readout_s


def residuals(x: np.ndarray, model: FlightModel, obs: Observations) -> np.ndarray:
    """Every residual in units of its uncertainty."""
    x_kick, x_cam = x[:N_KICK], x[N_KICK:N_KICK + N_CAMERA]
    pos = model.positions(x_kick, obs.times())
    uv, depth = project_params(x_cam, obs.centre_px, pos)
    track = ((uv - obs.uv_px) / obs.track_sd()[:, None]).ravel()
    seen_r = np.isfinite(obs.radius_px)
    # The fitted radii's scale against the ball's true size is an unknown of its own
    # (x[-2]), and so is an offset in pixels (x[-1], with a prior of SIZE_OFFSET_SD_PX):
    # the codec's blur, a lit ball's dim side against a bright sky, swell or shrink
    # every ball alike, by a share or by a part of a pixel, and only how the size
    # changes along the flight is the fits' to tell. The offset's prior carries that
    # doubt into the speed's standard error (issue 31: a ball 20 px across at the foot
    # and 8 px at the goal reads 3 % fast when every radius is 0.2 px small).
    offset = x[-1]
    r_model = math.exp(x_cam[6] + x[-2]) * model.radius_m / np.maximum(depth, 1e-3) + offset
    sizes = np.where(seen_r, (r_model - np.where(seen_r, obs.radius_px, 0.0))
                     / obs.size_sd(), 0.0)
    tuv, tdepth = project_params(x_cam, obs.centre_px, obs.world_taps_m)
    taps = ((tuv - obs.taps_px) / obs.tap_sd_px[:, None]).ravel()
    radius = math.exp(x_cam[6]) * model.radius_m / max(float(tdepth[4]), 1e-3) + offset
    behind = 1e3 * np.minimum(np.concatenate([depth, tdepth]) - 0.3, 0.0)
    return np.concatenate([track, sizes, taps,
                           [(radius - obs.rest_radius_px) / RADIUS_SD_PX,
                            offset / SIZE_OFFSET_SD_PX], behind])


def radius_sd(radius_px: np.ndarray) -> np.ndarray:
    """The uncertainty of a blob's radius in flight: a few per cent, and a fraction
    of a pixel however large (the codec's blur, the noise)."""
    return SIZE_SD_FLOOR_PX + SIZE_SD_FRACTION * radius_px


def _bounds() -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([SPEED_RANGE_MPS[0], LAUNCH_RANGE_DEG[0], AZIMUTH_RANGE_DEG[0],
                   -SPIN_RANGE_RPM, -SPIN_RANGE_RPM, -np.inf] + [-np.inf] * N_CAMERA
                  + [-SIZE_SCALE_RANGE, -SIZE_OFFSET_RANGE_PX])
    hi = np.array([SPEED_RANGE_MPS[1], LAUNCH_RANGE_DEG[1], AZIMUTH_RANGE_DEG[1],
                   SPIN_RANGE_RPM, SPIN_RANGE_RPM, np.inf] + [np.inf] * N_CAMERA
                  + [SIZE_SCALE_RANGE, SIZE_OFFSET_RANGE_PX])
    return lo, hi


def _start(model: FlightModel, obs: Observations, x_cam: np.ndarray) -> np.ndarray:
    """The kick's start: the best of a coarse grid of spinless kicks on the first
    half of the track, the strike half a frame before the first detection."""
    half = max(MIN_TRACK_POINTS // 2, len(obs.frames) // 2)
    t = obs.times()[:half]
    seen = obs.uv_px[:half]
    strike = (obs.frames[0] - 0.5) / obs.fps
    best, best_cost = None, math.inf
    for speed in START_SPEEDS_MPS:
        for elev in START_LAUNCHES_DEG:
            for az in START_AZIMUTHS_DEG:
                xk = np.array([speed, elev, az, 0.0, 0.0, strike])
                uv, depth = project_params(x_cam, obs.centre_px, model.positions(xk, t))
                if np.any(depth <= 0):
                    continue
                e = np.linalg.norm(uv - seen, axis=1)
                cost = float(np.sum(np.minimum(e, 50.0) ** 2))
                if cost < best_cost:
                    best, best_cost = xk, cost
    if best is None:
        raise MeasureError("no kick from the ball's spot reproduces the track (is the camera "
                           "in front of the ball and the goal?)")
    return best


def _used(model: FlightModel, x: np.ndarray, frames: np.ndarray, uv: np.ndarray, fps: float,
          rest_px: np.ndarray, rest_r: float) -> np.ndarray:
    """Frames of the flight proper: after the strike, off the ball's spot, before the
    goal line and the grass."""
    t_line, _, t_grass = model.end(x[:N_KICK])
    t = frames / fps
    off_spot = np.linalg.norm(uv - rest_px, axis=1) > 2.0 * rest_r
    return (t > x[5]) & (t <= min(t_line, t_grass)) & off_spot


def _solve(model: FlightModel, obs: Observations, x0: np.ndarray, loss: str,
           max_nfev: int = 200):
    from scipy.optimize import least_squares

    lo, hi = _bounds()
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)
    try:
        return least_squares(residuals, x0, args=(model, obs), bounds=(lo, hi), loss=loss,
                             f_scale=3.0, x_scale="jac", diff_step=1e-7, max_nfev=max_nfev)
    except (ValueError, np.linalg.LinAlgError) as exc:  # residuals not finite, and the like
        raise MeasureError(f"the fit failed ({str(exc)[:120]}): the track is not a kick from "
                           "the ball's spot seen by this camera") from None


def fit_kick(det: Detections, track: Track, camera_fit: CameraFit, taps: Taps,
             scenario: Scenario, readout_s: float = 0.0,
             cancel: Callable[[], bool] | None = None) -> Measurement:
    """The kick that best reproduces the track, with its standard errors.
    cancel() true: Stopped, between the fit's stages."""

    def check_cancel() -> None:
        if cancel is not None and cancel():
            raise Stopped("stopped")

    model = FlightModel(scenario)
    info = det.info
    world = np.vstack([goal_corners_m(scenario.goal_width_m, scenario.goal_height_m),
                       model.ball_m[None, :]])
    taps_px = np.vstack([np.array(taps.corners_px), np.array(det.rest_px)[None, :]])
    tap_sd = np.array([TAP_SD_PX] * 4 + [REST_SD_PX])
    rest = np.array(det.rest_px)

    def observations(frames: np.ndarray, uv: np.ndarray, radius: np.ndarray,
                     sd: np.ndarray | None = None, r_sd: np.ndarray | None = None
                     ) -> Observations:
        return Observations(frames, uv, radius, info.fps, info.height_px, readout_s, world,
                            taps_px, tap_sd, det.rest_radius_px, camera_fit.camera.centre_px,
                            sd, r_sd)

    refiner = Refiner(det)

    keep = np.linalg.norm(track.uv_px - rest, axis=1) > 2.0 * det.rest_radius_px
    frames, uv, radius = track.frames[keep], track.uv_px[keep], track.radius_px[keep]
    _enough(len(frames), "followed from the spot")
    obs = observations(frames, uv, np.full(len(frames), np.nan))
    x_cam = camera_fit.camera.params()
    x = np.concatenate([_start(model, obs, x_cam), x_cam, [0.0, 0.0]])
    # Robust first (a bad blob or two in the followed track), on the flight proper.
    for _ in range(2):
        used = _used(model, x, frames, uv, info.fps, rest, det.rest_radius_px)
        _enough(int(used.sum()), "in flight before the goal line")
        obs = observations(frames[used], uv[used], radius[used])
        check_cancel()
        x = _solve(model, obs, x, "soft_l1", max_nfev=60).x
    # The model as the gate: every frame's candidate nearest the fitted flight.
    for _ in range(2):
        frames, uv, radius, sd, r_sd = _regate(model, x, det, obs, info, refiner)
        used = _used(model, x, frames, uv, info.fps, rest, det.rest_radius_px)
        # Not over the goal's frame (part of the ball hidden in its white).
        camera = camera_fit.camera.with_params(x[N_KICK:N_KICK + N_CAMERA])
        ball_r = camera.ball_radius_px(model.positions(x[:N_KICK], frames / info.fps),
                                       model.radius_m)
        used &= frame_clearance_px(camera, scenario, uv) > ball_r + FRAME_MARGIN_PX
        _enough(int(used.sum()), "near the fitted flight")
        frames, uv, radius, sd, r_sd = (frames[used], uv[used], radius[used], sd[used],
                                        r_sd[used])
        obs = observations(frames, uv, radius, sd, r_sd)
        obs = observations(frames, uv, _size_gate(model, x, obs), sd, r_sd)
        check_cancel()
        result = _solve(model, obs, x, "linear")
        x = result.x
    return _measurement(model, obs, result, det, camera_fit, x, scenario)


def frame_clearance_px(camera: Camera, scenario: Scenario, uv_px: np.ndarray) -> np.ndarray:
    """How far each pixel lies from the goal frame's image (its posts and crossbar,
    POST_THICKNESS_M thick), in pixels: a ball seen over a white post loses the part
    in front of it, and its centroid moves by pixels."""
    half = scenario.goal_width_m / 2.0 + POST_THICKNESS_M / 2.0
    top = scenario.goal_height_m + POST_THICKNESS_M / 2.0
    bars = np.array([[[0.0, -half, 0.0], [0.0, -half, top]],
                     [[0.0, half, 0.0], [0.0, half, top]],
                     [[0.0, -half, top], [0.0, half, top]]])
    out = np.full(len(uv_px), np.inf)
    for a, b in bars:
        ends, depth = camera.project(np.array([a, b]))
        if np.any(depth <= 0):
            continue
        thick = camera.focal_px * POST_THICKNESS_M / 2.0 / float(depth.mean())
        seg = ends[1] - ends[0]
        s_ = np.clip(((uv_px - ends[0]) @ seg) / max(float(seg @ seg), 1e-9), 0.0, 1.0)
        d = np.linalg.norm(uv_px - (ends[0] + s_[:, None] * seg), axis=1) - thick
        out = np.minimum(out, d)
    return out


def _size_gate(model: FlightModel, x: np.ndarray, obs: Observations) -> np.ndarray:
    """The blobs' radii, those far off the fitted flight's size set aside (nan)."""
    n = len(obs.frames)
    sizes = residuals(x, model, obs)[2 * n: 3 * n]
    return np.where(np.abs(sizes) <= SIZE_GATE_SIGMAS, obs.radius_px, np.nan)


def _enough(n: int, where: str) -> None:
    if n < MIN_TRACK_POINTS:
        raise MeasureError(f"the ball was found in {n} frames {where}; the fit needs at least "
                           f"{MIN_TRACK_POINTS} (film at a higher frame rate, closer, or with "
                           "the whole flight in view)")


def _regate(model: FlightModel, x: np.ndarray, det: Detections, obs: Observations, info,
            refiner: Refiner) -> tuple[np.ndarray, ...]:
    """Each frame's candidate nearest the flight's reprojection, within the gate, its
    centre and radius refined by the streak fit (refine.py) where it fits: (frames,
    pixels, radii, their sd, the radii's sd); a frame not refined keeps its blob's
    centroid (TRACK_SD_PX) and no radius."""
    x_kick, x_cam = x[:N_KICK], x[N_KICK:N_KICK + N_CAMERA]
    res = residuals(x, model, obs)[: 2 * len(obs.frames)].reshape(-1, 2) \
        * obs.track_sd()[:, None]
    spread = 1.4826 * float(np.median(np.linalg.norm(res, axis=1))) if len(res) else 1.0
    gate = max(GATE_MIN_PX, GATE_SIGMAS * spread)
    t_line, _, _ = model.end(x_kick)
    last = min(len(det.candidates) - 1, int(math.ceil(t_line * info.fps)) + 1)
    first = max(1, int(math.floor(x_kick[5] * info.fps)))
    focal = math.exp(x_cam[6])
    rows = []
    for k in range(first, last + 1):
        cands = det.candidates[k]
        if not cands:
            continue
        # A row's time depends on the row: use the predicted row (a pixel off is
        # a readout's 1/H, far below a frame).
        t0 = np.array([k / info.fps])
        pred, depth = project_params(x_cam, obs.centre_px, model.positions(x_kick, t0))
        t = t0 + (pred[0, 1] / info.height_px - 0.5) * obs.readout_s
        # The flight's image half a frame either side: the blur of a 180-degree shutter,
        # where the streak fit starts.
        around = np.concatenate([t, t - 0.25 / info.fps, t + 0.25 / info.fps])
        pred, depth = project_params(x_cam, obs.centre_px, model.positions(x_kick, around))
        if depth[0] <= 0:
            continue
        picked = pick(cands, pred[0], gate)
        if picked is None:
            continue
        uv, radius, sd, r_sd = picked[0], math.nan, TRACK_SD_PX, math.nan
        if math.isfinite(picked[1]):  # one whole blob: fit it
            i = int(np.argmin([math.hypot(c.u_px - uv[0], c.v_px - uv[1]) for c in cands]))
            got = refiner.at(k, i, focal * model.radius_m / float(depth[0]), pred[2] - pred[1])
            if got is not None and float(np.linalg.norm(got.uv_px - pred[0])) <= gate:
                uv, radius, sd, r_sd = got.uv_px, got.radius_px, got.sd_px, got.radius_sd_px
        rows.append((k, uv[0], uv[1], radius, sd, r_sd))
    out = np.array(rows, dtype=np.float64).reshape(-1, 6)
    return (out[:, 0].astype(np.int64), out[:, 1:3].copy(), out[:, 3].copy(),
            out[:, 4].copy(), out[:, 5].copy())


def _measurement(model: FlightModel, obs: Observations, result, det: Detections,
                 camera_fit: CameraFit, x: np.ndarray, scenario: Scenario) -> Measurement:
    jac = result.jac
    m, n = jac.shape
    n_track = 2 * len(obs.frames)
    chi2 = float(result.fun @ result.fun) / max(m - n, 1)
    # Columns scaled to unit norm first: the unknowns' units differ by orders of
    # magnitude (radians, metres, rpm), and an unscaled inverse loses the small
    # directions, the very ones that carry the uncertainty.
    norms = np.linalg.norm(jac, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    scaled = jac / norms
    try:
        cov = np.linalg.pinv(scaled.T @ scaled, rcond=1e-15, hermitian=True) \
            / np.outer(norms, norms) * max(1.0, chi2) * correlation_factor(
                result.fun[:n_track].reshape(-1, 2))
    except np.linalg.LinAlgError:
        raise MeasureError("the fit's uncertainty cannot be computed (the track does not "
                           "determine the kick)") from None
    cov_k = cov[:N_KICK, :N_KICK]
    x_kick = x[:N_KICK]

    def derived(xk: np.ndarray) -> np.ndarray:
        t = terms_of(xk)
        _, cross, _ = model.end(xk)
        return np.array([t[3], t[4], model.bend_left_m(xk), cross[1], cross[2]])

    d0 = derived(x_kick)
    grad = np.zeros((len(d0), N_KICK))
    for j in range(N_KICK):
        h = 1e-4 * max(1.0, abs(x_kick[j]))
        xp = x_kick.copy()
        xp[j] += h
        dp = derived(xp)
        dp[1] = d0[1] + ((dp[1] - d0[1] + 180.0) % 360.0 - 180.0)  # the tilt wraps
        grad[:, j] = (dp - d0) / h
    cov_d = grad @ cov_k @ grad.T
    sd_k = np.sqrt(np.maximum(np.diag(cov_k), 0.0))
    sd_d = np.sqrt(np.maximum(np.diag(cov_d), 0.0))
    t = terms_of(x_kick)
    terms = LaunchTerms(*(float(v) for v in t))
    se = {"speed_mps": float(sd_k[0]), "launch_deg": float(sd_k[1]),
          "azimuth_deg": float(sd_k[2]), "spin_rpm": float(sd_d[0]),
          "tilt_deg": float(min(sd_d[1], 180.0)), "bend_left_m": float(sd_d[2]),
          "strike_s": float(sd_k[5])}
    track_res = result.fun[:n_track].reshape(-1, 2) * obs.track_sd()[:, None]
    rms = float(np.sqrt(np.mean(np.sum(track_res**2, axis=1))))
    camera = camera_fit.camera.with_params(x[N_KICK:N_KICK + N_CAMERA])
    notes = []
    if se["spin_rpm"] > MAX_SPIN_SE_RPM:
        notes.append(f"the spin is not measurable from this clip: its standard error is "
                     f"{se['spin_rpm']:.0f} rpm (a flight that barely bends, seen from "
                     "behind, does not tell it)")
    elif terms.spin_rpm <= 2.0 * se["spin_rpm"]:
        notes.append("the spin is within two standard errors of none: its axis is not measured")
    n_taps = n_track + len(obs.frames)
    tap_res = result.fun[n_taps:n_taps + 10].reshape(-1, 2) * obs.tap_sd_px[:, None]
    tap_rms = float(np.sqrt(np.mean(tap_res**2)))
    m = Measurement(
        terms=terms, se=se, bend_left_m=float(d0[2]), cross_yz_m=(float(d0[3]), float(d0[4])),
        strike_s=float(x_kick[5]), track_t_s=obs.frames / obs.fps, track_px=obs.uv_px.copy(),
        frames_used=len(obs.frames), frames_total=det.info.frames, residual_px=rms,
        camera=camera, tap_residual_px=tap_rms, fps=det.info.fps, notes=tuple(notes))
    end_r = float(camera.ball_radius_px(model.positions(x_kick, obs.frames[-1:] / obs.fps),
                                        model.radius_m)[0])
    m = dataclasses.replace(m, limits=limits_of(m, end_r, det.rest_rim_contrast))
    judge(m)
    return m


def limits_of(m: Measurement, end_radius_px: float, rim_contrast: float = math.inf
              ) -> tuple[str, ...]:
    """What bounds the measurement beyond its standard errors, in a coach's words: the
    tracker's largest bias on clips made outside the project (SYSTEMATIC_*, the table
    of docs/measure.md), a ball too small at the end of its track to be sized, and a
    ball whose shaded side is about as dark as the grass (its outline half unseen)."""
    kmh = 3.6 * SYSTEMATIC_SPEED_SHARE * m.terms.speed_mps
    out = [f"blur, noise, light and compression: expect up to {100 * SYSTEMATIC_SPEED_SHARE:.0f}"
           f" % (about {kmh:.0f} km/h) in speed and {SYSTEMATIC_ANGLE_DEG:g} degrees in launch "
           "and direction beyond the give or take (twice that for a clip compressed again by a "
           "messaging app)"]
    if end_radius_px < SMALL_BALL_PX:
        out.append(f"the ball is {2 * end_radius_px:.0f} px across in the last frame used: "
                   f"its size tells its distance poorly; film closer or zoom in (expect up to "
                   f"{100 * SMALL_BALL_SPEED_SHARE:.0f} % in speed)")
    if rim_contrast < LOW_RIM_CONTRAST:
        out.append(f"the ball's shaded side is only {rim_contrast:.0f} grey levels off the "
                   f"grass, so part of its outline is not seen: expect up to "
                   f"{100 * LOW_RIM_SPEED_SHARE:.0f} % in speed (film with the sun behind "
                   "the camera)")
    return tuple(out)


def correlation_factor(track_residuals: np.ndarray) -> float:
    """How much more the kick is in doubt than independent frames would say: the
    track's residuals, frame after frame, are not independent where the ball's
    centre is off by something smooth along the flight (a rolling shutter not told,
    the light, the codec), and then n frames tell as much as n (1 - rho) / (1 + rho)
    (rho: their lag-one autocorrelation, the larger of u's and v's)."""
    if len(track_residuals) < 4:
        return 1.0
    rhos = []
    for col in track_residuals.T:
        c = col - col.mean()
        den = float(c @ c)
        rhos.append(float(c[1:] @ c[:-1]) / den if den > 0 else 0.0)
    rho = min(max(max(rhos), 0.0), MAX_RHO)
    return (1.0 + rho) / (1.0 - rho)


def check_repeats(det: Detections, name: str) -> None:
    """Refuse a clip whose frames repeat (re-timed to a rate it was not filmed at):
    timed at the stated rate, its ball flies several times too slowly, and the fit
    runs to the edge of what a kick can be. Judged on the frames where something
    moves (a frame's blobs against the one before's): a still scene before the kick
    may repeat exactly in a compressed clip, a ball in flight never does."""
    moving = repeats = 0
    for before, now in zip(det.candidates, det.candidates[1:], strict=False):
        if not before or not now:
            continue
        moving += 1
        a = np.array([[c.u_px, c.v_px] for c in before])
        b = np.array([[c.u_px, c.v_px] for c in now])
        if len(a) == len(b) and float(np.max(np.abs(a - b))) < REPEAT_PX:
            repeats += 1
    if moving < MIN_TRACK_POINTS:
        return
    share = repeats / moving
    if share > MAX_REPEAT_SHARE:
        fps = det.info.fps
        raise MeasureError(
            f"{name} repeats its frames ({100 * share:.0f} % of the frames with the ball "
            f"moving show it where the frame before did): it states {fps:g} fps but was "
            f"filmed at about {fps * (1.0 - share):.0f}; export it at the rate it was filmed")


def judge(m: Measurement) -> None:
    """Refuse a fit that is not a kick's (see MAX_FIT_RESIDUAL_PX)."""
    t = m.terms
    tilt = math.radians(t.axis_tilt_deg)
    x = np.array([t.speed_mps, t.launch_deg, t.azimuth_deg, t.spin_rpm * math.cos(tilt),
                  t.spin_rpm * math.sin(tilt)])
    if not math.isfinite(m.residual_px) or m.residual_px > MAX_FIT_RESIDUAL_PX:
        raise MeasureError(f"the ball's track does not fit a flight: {m.residual_px:.0f} px "
                           f"off (the most accepted is {MAX_FIT_RESIDUAL_PX:g} px); check the "
                           "taps, and that the camera stood still")
    if m.tap_residual_px > MAX_TAP_RESIDUAL_PX:
        raise MeasureError(f"with the track, the taps fit the camera to "
                           f"{m.tap_residual_px:.0f} px (the most accepted is "
                           f"{MAX_TAP_RESIDUAL_PX:g} px); check the corners and the ball")
    lo_f, hi_f = HFOV_RANGE_DEG
    if not lo_f <= m.camera.hfov_deg <= hi_f:
        raise MeasureError(f"the fit needs a lens of {m.camera.hfov_deg:.0f} degrees across; "
                           f"a phone's is {lo_f:g}-{hi_f:g}: the track and the taps do not "
                           "agree (check the corners, and the clip's frame rate)")
    lo, hi = _bounds()
    words = ("speed", "launch", "azimuth", "backspin", "sidespin")
    units = ("m/s", "deg", "deg", "rpm", "rpm")
    for j, (what, unit) in enumerate(zip(words, units, strict=True)):
        edge = EDGE_SHARE * (hi[j] - lo[j])
        if x[j] <= lo[j] + edge or x[j] >= hi[j] - edge:
            end = lo[j] if x[j] <= lo[j] + edge else hi[j]
            raise MeasureError(f"the fit ran to the edge of what a kick can be ({what} "
                               f"{end:g} {unit}): the track is not a kick's at this frame "
                               "rate (check the clip's rate, and the taps)")
    if m.se["speed_mps"] > MAX_SPEED_SE_SHARE * m.terms.speed_mps:
        raise MeasureError(f"the speed is not measured: {m.speed_kmh:.0f} km/h, give or take "
                           f"{3.6 * m.se['speed_mps']:.0f} (more than a quarter of it); film "
                           "closer, or with more of the flight in view")


def measure_clip(path, taps: Taps, scenario: Scenario, readout_s: float = 0.0,
                 cancel: Callable[[], bool] | None = None,
                 name: str | None = None) -> Measurement:
    """The whole measurement of one clip: the taps' geometry, the clip's bounds and
    the camera first (one frame decoded), then decode and detect, follow the ball,
    fit the kick, and judge the fit. cancel() true: Stopped; name: the clip as the
    person knows it."""
    if not (math.isfinite(readout_s) and 0.0 <= readout_s <= 0.1):
        raise MeasureError(f"the rolling shutter's readout must lie in 0-100 ms, got "
                           f"{readout_s * 1e3:g} ms")
    name = name or Path(path).name
    taps.check_goal_shape()  # before any decoding: corners in a line cost nothing
    taps.check_seen_from_front()
    info, _ = probe(path, name)
    cam = solve_camera(taps, info.width_px, info.height_px, scenario.ball_position_m,
                       scenario.goal_width_m, scenario.goal_height_m)
    det = detect(path, taps.ball_px, cancel, name)
    check_repeats(det, name)
    if (det.info.width_px, det.info.height_px) != (info.width_px, info.height_px):
        raise MeasureError(f"{name} decodes at {det.info.width_px} x {det.info.height_px} px "
                           f"after a first frame of {info.width_px} x {info.height_px}")
    track = follow(det)
    m = fit_kick(det, track, cam, taps, scenario, readout_s, cancel)
    notes = list(m.notes)
    if det.info.cut_short:
        notes.append(f"the clip stops after {det.info.frames} of the {det.info.declared_frames} "
                     "frames its file declares: it was cut short (an unfinished copy?)")
    return dataclasses.replace(m, notes=tuple(notes))
