"""A pinhole camera, and its pose and focal length from five taps on the first
frame: the goal's four corners and the ball at rest.

Model. Square pixels, the principal point at the frame's centre, no lens
distortion (a phone's main camera, its distortion corrected by the phone). A
world point X (the scenario's frame: x from the goal line into the pitch, y
across, z up, metres) is seen at

    X_c = R(rvec) X + t,   u = c_u + f X_c[0] / X_c[2],   v = c_v + f X_c[1] / X_c[2]

with f the focal length in pixels. Seven unknowns (rvec, t, ln f) against ten
numbers tapped (four corners and the ball, two pixels each): the goal's mouth
gives its plane's homography, and the ball's spot, metres in front of that plane,
fixes the depth that a homography alone leaves to the focal length.

The corners are the goal mouth's, where the inside of each post meets the grass
and the underside of the crossbar (7.32 x 2.44 m between them), tapped in the
order left post's foot, left post's top, right post's top, right post's foot as
the camera sees them; the kicker's left is -y in the scenario's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics.measure import MeasureError

# A tap is a coach's finger on a tablet or a number typed from a still: good to a
# couple of pixels (the weight the taps carry against the track in fit.py).
TAP_SD_PX = 2.0
# The pose must reproduce the taps: more than this (RMS) and the five points are
# not a goal and a ball seen by one pinhole camera (wrong order, a typo).
MAX_TAP_RESIDUAL_PX = 8.0
# The goal must be big enough in the frame to measure from: its mouth at least
# this wide in pixels (at 720p a goal 40 m away is about 200 px wide).
MIN_GOAL_WIDTH_PX = 40.0
MIN_TURN_SINE = 0.05  # a goal's corner turns by 90 degrees head on, by more than 3 seen askew
# Fields of view (across the frame's longer side) tried to start the pose: a
# phone's wide lens to a long zoom.
START_FOVS_DEG = (120.0, 100.0, 85.0, 70.0, 60.0, 50.0, 42.0, 35.0, 28.0, 20.0, 12.0, 6.0)
N_REFINED_STARTS = 3


def rotation_matrix(rvec: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation of angle |rvec| about rvec."""
    rvec = np.asarray(rvec, dtype=np.float64)
    theta = float(np.linalg.norm(rvec))
    if theta < 1e-12:
        return np.eye(3)
    k = rvec / theta
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * kx + (1.0 - math.cos(theta)) * (kx @ kx)


def rotation_vector(r: np.ndarray) -> np.ndarray:
    """The inverse of rotation_matrix (angles up to pi)."""
    cos_t = np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)
    theta = math.acos(cos_t)
    if theta < 1e-12:
        return np.zeros(3)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if math.pi - theta < 1e-6:  # near a half turn the antisymmetric part vanishes
        vals, vecs = np.linalg.eigh((r + r.T) / 2.0)
        return vecs[:, np.argmax(vals)] * theta
    return w / (2.0 * math.sin(theta)) * theta


@dataclass(frozen=True)
class Camera:
    """A calibrated pinhole camera: frame size, focal length and pose."""

    width_px: int
    height_px: int
    focal_px: float
    rvec: tuple[float, float, float]  # world -> camera rotation (Rodrigues)
    tvec_m: tuple[float, float, float]  # world -> camera translation

    def __post_init__(self) -> None:
        if not (self.width_px >= 16 and self.height_px >= 16):
            raise MeasureError(f"a frame must be at least 16 x 16 px, got "
                               f"{self.width_px} x {self.height_px}")
        if not (math.isfinite(self.focal_px) and self.focal_px > 0):
            raise MeasureError(f"the focal length must be positive, got {self.focal_px}")
        if not all(math.isfinite(x) for x in (*self.rvec, *self.tvec_m)):
            raise MeasureError("the camera's pose must be finite")

    @property
    def centre_px(self) -> tuple[float, float]:
        return (self.width_px / 2.0, self.height_px / 2.0)

    @property
    def rotation(self) -> np.ndarray:
        return rotation_matrix(np.array(self.rvec))

    @property
    def position_m(self) -> np.ndarray:
        """The camera's centre in the world: -R^T t."""
        return -self.rotation.T @ np.array(self.tvec_m)

    @property
    def hfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.width_px / (2.0 * self.focal_px)))

    def params(self) -> np.ndarray:
        """The seven unknowns of a fit: rvec, t, ln f."""
        return np.array([*self.rvec, *self.tvec_m, math.log(self.focal_px)])

    def with_params(self, x: np.ndarray) -> Camera:
        return Camera(self.width_px, self.height_px, float(math.exp(x[6])),
                      tuple(float(v) for v in x[:3]), tuple(float(v) for v in x[3:6]))

    def to_camera(self, points_m: np.ndarray) -> np.ndarray:
        return np.asarray(points_m, dtype=np.float64) @ self.rotation.T + np.array(self.tvec_m)

    def project(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n, 2) pixels and (n,) depths in metres of world points (n, 3)."""
        return project_params(self.params(), self.centre_px, points_m)

    def ball_radius_px(self, points_m: np.ndarray, radius_m: float) -> np.ndarray:
        """The apparent radius of a ball centred at each point."""
        depth = self.to_camera(points_m)[:, 2]
        return self.focal_px * radius_m / np.maximum(depth, 1e-6)

    @staticmethod
    def looking_at(position_m, target_m, width_px: int, height_px: int, hfov_deg: float,
                   roll_deg: float = 0.0) -> Camera:
        """A camera at position_m looking at target_m, level (up is +z) but for a
        roll about its axis: the synthetic clips' cameras."""
        c = np.asarray(position_m, dtype=np.float64)
        forward = np.asarray(target_m, dtype=np.float64) - c
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        roll = math.radians(roll_deg)
        right, down = (math.cos(roll) * right + math.sin(roll) * down,
                       -math.sin(roll) * right + math.cos(roll) * down)
        r = np.stack([right, down, forward])  # rows: the camera's axes in the world
        focal = width_px / (2.0 * math.tan(math.radians(hfov_deg) / 2.0))
        return Camera(width_px, height_px, focal, tuple(float(v) for v in rotation_vector(r)),
                      tuple(float(v) for v in -r @ c))


def project_params(x: np.ndarray, centre_px, points_m: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Pixels and depths of world points for camera parameters x (rvec, t, ln f)."""
    cam = np.asarray(points_m, dtype=np.float64) @ rotation_matrix(x[:3]).T + x[3:6]
    depth = cam[:, 2]
    safe = np.where(np.abs(depth) > 1e-9, depth, 1e-9)
    f = math.exp(x[6])
    uv = np.stack([centre_px[0] + f * cam[:, 0] / safe, centre_px[1] + f * cam[:, 1] / safe],
                  axis=1)
    return uv, depth


def goal_corners_m(goal_width_m: float, goal_height_m: float) -> np.ndarray:
    """The mouth's corners in tap order: left foot, left top, right top, right foot
    (the kicker's left is -y)."""
    y = goal_width_m / 2.0
    return np.array([[0.0, -y, 0.0], [0.0, -y, goal_height_m], [0.0, y, goal_height_m],
                     [0.0, y, 0.0]])


@dataclass(frozen=True)
class Taps:
    """The five points tapped on the first frame, in pixels."""

    corners_px: tuple[tuple[float, float], ...]  # four, in tap order
    ball_px: tuple[float, float]

    def __post_init__(self) -> None:
        if len(self.corners_px) != 4 or any(len(c) != 2 for c in self.corners_px):
            raise MeasureError(f"the goal needs 4 corners of 2 pixels each, got "
                               f"{len(self.corners_px)}")
        if len(self.ball_px) != 2:
            raise MeasureError("the ball needs 2 pixels (u, v)")
        if not all(math.isfinite(v) for c in (*self.corners_px, self.ball_px) for v in c):
            raise MeasureError("every tapped pixel must be a finite number")

    def array(self) -> np.ndarray:
        """(5, 2): the four corners, then the ball."""
        return np.array([*self.corners_px, self.ball_px], dtype=np.float64)

    def check_in_frame(self, width_px: int, height_px: int) -> None:
        for name, (u, v) in zip(("corner 1", "corner 2", "corner 3", "corner 4", "the ball"),
                                self.array(), strict=True):
            if not (0 <= u <= width_px and 0 <= v <= height_px):
                raise MeasureError(f"{name} ({u:g}, {v:g}) px lies outside the "
                                   f"{width_px} x {height_px} px frame")

    def check_seen_from_front(self) -> None:
        """The goal as a camera in front of it sees it, upright: each post's foot
        below its top, the left post left of the right, and the ball below the
        crossbar (it lies on the grass before the goal). Checked before a clip is
        decoded: taps that cannot be a goal cost no worker time."""
        lf, lt, rt, rf = (np.array(c, dtype=np.float64) for c in self.corners_px)
        order = ("tap them in order: left post's foot, left post's top, right post's top, "
                 "right post's foot, as the camera sees them")
        if not (lf[1] > lt[1] and rf[1] > rt[1]):
            raise MeasureError(f"the four corners do not make a goal seen from the front: "
                               f"each post's foot must be below its top in the frame; {order}")
        if not (rf[0] > lf[0] and rt[0] > lt[0]):
            raise MeasureError(f"the four corners do not make a goal seen from the front: the "
                               f"left post must be left of the right post; {order}")
        u, v = self.ball_px
        s = (u - lt[0]) / (rt[0] - lt[0])
        bar_v = lt[1] + s * (rt[1] - lt[1])  # the crossbar's line, at the ball's column
        if not v > bar_v:
            raise MeasureError(f"the ball ({u:g}, {v:g}) px is above the crossbar in the frame; "
                               "it lies on the grass in front of the goal: tap its centre")

    def check_goal_shape(self) -> None:
        """The corners must make a convex quadrilateral in tap order, big enough."""
        c = np.array(self.corners_px, dtype=np.float64)
        edges = np.roll(c, -1, axis=0) - c
        cross = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] \
            - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
        # Each turn by at least MIN_TURN_SINE (3 degrees), not merely a sign: four
        # corners in a line differ from zero by rounding alone.
        lengths = np.linalg.norm(edges, axis=1)
        sine = cross / np.maximum(lengths * np.roll(lengths, -1), 1e-12)
        if not (np.all(sine > MIN_TURN_SINE) or np.all(sine < -MIN_TURN_SINE)):
            raise MeasureError("the four corners do not make a goal: tap them in order, left "
                               "post's foot, left post's top, right post's top, right post's "
                               "foot, with no edge crossing another")
        width = 0.5 * (np.linalg.norm(c[3] - c[0]) + np.linalg.norm(c[2] - c[1]))
        if width < MIN_GOAL_WIDTH_PX:
            raise MeasureError(f"the goal is {width:.0f} px wide in the frame; measuring needs "
                               f"at least {MIN_GOAL_WIDTH_PX:g} px (film closer or zoom in)")


@dataclass(frozen=True)
class CameraFit:
    camera: Camera
    tap_residual_px: float  # RMS over the ten tapped numbers


def solve_camera(taps: Taps, width_px: int, height_px: int, ball_m, goal_width_m: float,
                 goal_height_m: float) -> CameraFit:
    """The pose and focal length that best reproduce the five taps."""
    from scipy.optimize import least_squares

    taps.check_in_frame(width_px, height_px)
    taps.check_goal_shape()
    taps.check_seen_from_front()
    world = np.vstack([goal_corners_m(goal_width_m, goal_height_m),
                       np.asarray(ball_m, dtype=np.float64)[None, :]])
    seen = taps.array()
    centre = (width_px / 2.0, height_px / 2.0)

    def residuals(x: np.ndarray) -> np.ndarray:
        uv, depth = project_params(x, centre, world)
        # Points behind the camera cannot be seen: a large smooth penalty.
        behind = np.minimum(depth - 0.5, 0.0)
        return np.concatenate([(uv - seen).ravel(), 1e3 * behind])

    best = None
    longer = max(width_px, height_px)
    starts = []
    for fov in START_FOVS_DEG:
        focal = longer / (2.0 * math.tan(math.radians(fov) / 2.0))
        x0 = _pose_start(world, seen, centre, focal)
        if x0 is not None:
            r = residuals(x0)
            starts.append((float(r @ r), x0))
    # The full fit from the few starts that fit the taps best (OpenCV's poses are
    # cheap, the least squares is not).
    for _, x0 in sorted(starts, key=lambda s: s[0])[:N_REFINED_STARTS]:
        fit = least_squares(residuals, x0, method="lm", max_nfev=200)
        cost = float(fit.fun @ fit.fun)
        if best is None or cost < best[0]:
            best = (cost, fit.x)
    if best is None:
        raise MeasureError("the five taps give no camera pose (the corners do not make a goal)")
    x = best[1]
    camera = Camera(width_px, height_px, float(math.exp(x[6])),
                    tuple(float(v) for v in x[:3]), tuple(float(v) for v in x[3:6]))
    uv, depth = camera.project(world)
    rms = float(np.sqrt(np.mean(np.square(uv - seen))))
    check_pose(camera, rms, depth)
    return CameraFit(camera, rms)


def check_pose(camera: Camera, tap_rms_px: float, depths_m: np.ndarray) -> None:
    """A pose that explains the taps, in front of the goal, with both in view."""
    if tap_rms_px > MAX_TAP_RESIDUAL_PX or np.any(depths_m <= 0):
        raise MeasureError(
            f"the four corners and the ball do not make a goal and a ball seen by one camera "
            f"(they fit to {tap_rms_px:.1f} px RMS; the limit is {MAX_TAP_RESIDUAL_PX:g} px): "
            "check the corners' order (left foot, left top, right top, right foot) and the "
            "ball's pixel")
    if camera.position_m[0] <= 0:
        raise MeasureError("the taps put the camera behind the goal line; the corners' order "
                           "is left foot, left top, right top, right foot as the camera sees them")


def _pose_start(world: np.ndarray, seen: np.ndarray, centre, focal: float) -> np.ndarray | None:
    """A pose for a given focal length by OpenCV's SQPnP, as a fit's start."""
    import cv2

    k = np.array([[focal, 0.0, centre[0]], [0.0, focal, centre[1]], [0.0, 0.0, 1.0]])
    try:
        ok, rvec, tvec = cv2.solvePnP(world, seen, k, None, flags=cv2.SOLVEPNP_SQPNP)
    except cv2.error:
        return None
    if not ok:
        return None
    return np.concatenate([rvec.ravel(), tvec.ravel(), [math.log(focal)]])
