"""The clip's first frame as a board in the scene that the coach taps (issue 31): the
goal's four corners, then the ball, each marked on the frame where it was tapped.

Why a board in the scene and not the background: viser 1.1.1's image node reports
a tap as a ray in the world, and the scene's camera zooms (a pinch) and pans (two
fingers) on a tablet, so the coach can tap a corner to the pixel. The board stands
far out behind the kicker's end (BOARD_CENTRE_M), where no preset looks, and a
screen's camera is moved straight in front of it while that screen taps.

Every tap is checked here, on the server: the ray finite, hitting the board from the
front, the pixel inside the frame. viser runs the callbacks in a thread pool, out of
order: the taps change under one lock, and the board is drawn from a numbered
snapshot, an older drawing never replacing a newer one.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np

# What each tap is, in order (the order of `--corners`, then `--ball-px`).
TAP_NAMES = ("the left post's foot", "the left post's top", "the right post's top",
             "the right post's foot", "the ball's centre, at rest")
TAP_SHORT = ("1 left foot", "2 left top", "3 right top", "4 right foot", "5 ball")
BOARD_CENTRE_M = np.array([600.0, 0.0, 12.0])  # behind every preset's camera
BOARD_WIDTH_M = 16.0
BOARD_MAX_PX = 1920  # the frame shown at most this wide (a 4K clip is shrunk to it)
FILL = 0.92  # the board fills this share of the canvas's tighter side
# The board's axes in the world: its image's right is -y, its up +z, and it faces the
# camera that looks at it along +x (its front, the side viser draws, is local +z;
# its rows are sent bottom first, see _draw).
BOARD_ROTATION = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
MARK_BGR = ((0, 220, 255), (0, 220, 255), (0, 220, 255), (0, 220, 255), (255, 80, 255))


@dataclass(frozen=True)
class Frame:
    """The frame tapped on: its size in the clip's pixels and the board's size."""

    width_px: int
    height_px: int

    @property
    def board_height_m(self) -> float:
        return BOARD_WIDTH_M * self.height_px / self.width_px


def board_wxyz() -> tuple[float, float, float, float]:
    from viser import transforms

    return tuple(float(v) for v in transforms.SO3.from_matrix(BOARD_ROTATION).wxyz)


def pixel_of_ray(frame: Frame, origin, direction) -> tuple[float, float] | str:
    """The clip's pixel (u, v) a tap's ray meets on the board, or why it is not one
    (a line a coach can read)."""
    try:
        o = np.asarray(origin, dtype=np.float64).reshape(3)
        d = np.asarray(direction, dtype=np.float64).reshape(3)
    except (TypeError, ValueError):
        return "the tap's ray is not three numbers"
    if not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))) or float(d @ d) < 1e-12:
        return "the tap's ray is not a direction"
    normal = BOARD_ROTATION[:, 2]
    facing = float(d @ normal)
    if facing >= -1e-9:
        return "the tap did not reach the frame"
    t = float((BOARD_CENTRE_M - o) @ normal) / facing
    if not (math.isfinite(t) and t > 0):
        return "the tap did not reach the frame"
    local = BOARD_ROTATION.T @ (o + t * d - BOARD_CENTRE_M)
    u = (local[0] / BOARD_WIDTH_M + 0.5) * frame.width_px
    v = (0.5 - local[1] / frame.board_height_m) * frame.height_px
    edge = 1e-6  # an edge tap's rounding
    if not (-edge <= u <= frame.width_px + edge and -edge <= v <= frame.height_px + edge):
        return (f"that tap lies off the frame ({u:.0f}, {v:.0f} px; the frame is "
                f"{frame.width_px} x {frame.height_px}): tap inside the picture")
    return float(min(max(u, 0.0), frame.width_px)), float(min(max(v, 0.0), frame.height_px))


def board_pose(frame: Frame, fov_rad: float, aspect: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """(eye, look-at) of a camera square in front of the board, the board filling
    FILL of the canvas's tighter side."""
    half_v = math.tan(max(min(fov_rad, 2.5), 0.2) / 2.0)
    aspect = aspect if math.isfinite(aspect) and aspect > 0.1 else 1.0
    need = max(frame.board_height_m / 2.0 / half_v, BOARD_WIDTH_M / 2.0 / (half_v * aspect))
    eye = BOARD_CENTRE_M + BOARD_ROTATION[:, 2] * need / FILL
    return eye, BOARD_CENTRE_M.copy()


def next_words(n_taps: int) -> str:
    """What to tap next, for the board's caption."""
    if n_taps >= len(TAP_NAMES):
        return "All five tapped: press Measure kick"
    return f"Tap {n_taps + 1} of {len(TAP_NAMES)}: {TAP_NAMES[n_taps]}"


def marked(frame_bgr: np.ndarray, taps: list[tuple[float, float]], scale: float,
           caption: str = "") -> np.ndarray:
    """The frame (already at scale of the clip's pixels) with each tap marked: a ring
    and a cross at its pixel, its number and name beside it, and the goal's mouth
    drawn once its four corners are in; a caption (what to tap next) at its top."""
    import cv2

    img = frame_bgr.copy()
    h, w = img.shape[:2]
    if caption:
        size = max(0.6, w / 1100)
        thick = max(1, round(w / 700))
        (tw, th), base = cv2.getTextSize(caption, cv2.FONT_HERSHEY_SIMPLEX, size, thick)
        pad = round(th * 0.6)
        cv2.rectangle(img, (0, 0), (tw + 2 * pad, th + base + 2 * pad), (30, 30, 30), -1)
        cv2.putText(img, caption, (pad, pad + th), cv2.FONT_HERSHEY_SIMPLEX, size,
                    (255, 255, 255), thick, cv2.LINE_AA)
    line = max(1, round(w / 900))
    ring = max(8, round(w / 60))
    pts = [(u * scale, v * scale) for u, v in taps]
    if len(pts) >= 4:
        quad = np.array([[round(x * 16), round(y * 16)] for x, y in pts[:4]], np.int32)
        cv2.polylines(img, [quad], True, (0, 220, 255), line, cv2.LINE_AA, 4)
    for i, (x, y) in enumerate(pts):
        c = (round(x * 16), round(y * 16))
        colour = MARK_BGR[i]
        cv2.circle(img, c, ring * 16, (0, 0, 0), line + 2, cv2.LINE_AA, 4)
        cv2.circle(img, c, ring * 16, colour, line, cv2.LINE_AA, 4)
        for dx, dy in ((1, 0), (0, 1)):
            a = (round((x - dx * ring * 0.6) * 16), round((y - dy * ring * 0.6) * 16))
            b = (round((x + dx * ring * 0.6) * 16), round((y + dy * ring * 0.6) * 16))
            cv2.line(img, a, b, colour, line, cv2.LINE_AA, 4)
        at = (int(x + ring + 2), int(y - ring - 2))
        size = max(0.5, w / 1300)
        cv2.putText(img, TAP_SHORT[i], at, cv2.FONT_HERSHEY_SIMPLEX, size, (0, 0, 0),
                    line + 1, cv2.LINE_AA)
        cv2.putText(img, TAP_SHORT[i], at, cv2.FONT_HERSHEY_SIMPLEX, size, colour, line,
                    cv2.LINE_AA)
    return img


class TapBoard:
    """The board in the scene, the taps on it, and the screens that are tapping."""

    def __init__(self, server) -> None:
        self.server = server
        self.lock = threading.Lock()
        self.frame: Frame | None = None
        self.still: np.ndarray | None = None  # BGR, at most BOARD_MAX_PX wide
        self.scale = 1.0  # the still's pixels per clip pixel
        self.taps: list[tuple[float, float]] = []
        self.version = 0
        self.drawn = 0
        self.saved_views: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.watched: set[int] = set()  # screens whose camera reports are watched
        self.relooked: dict[int, float] = {}
        self.image = server.scene.add_image(
            "/video_taps/board", np.full((9, 16, 3), 40, dtype=np.uint8), BOARD_WIDTH_M,
            BOARD_WIDTH_M * 9 / 16, format="jpeg", jpeg_quality=90, position=BOARD_CENTRE_M,
            wxyz=board_wxyz(), visible=False, cast_shadow=False, receive_shadow=False)

    def show_frame(self, first_bgr: np.ndarray) -> None:
        """A new clip's first frame on the board, its taps cleared (from the worker)."""
        import cv2

        h, w = first_bgr.shape[:2]
        scale = min(1.0, BOARD_MAX_PX / w)
        still = first_bgr if scale == 1.0 else cv2.resize(
            first_bgr, (round(w * scale), round(h * scale)), interpolation=cv2.INTER_AREA)
        with self.lock:
            self.frame, self.still, self.scale = Frame(w, h), still, scale
            self.taps = []
            self.version += 1
            version = self.version
        self.image.render_width = BOARD_WIDTH_M
        self.image.render_height = Frame(w, h).board_height_m
        self._draw(version)

    def add(self, origin, direction) -> tuple[int, tuple[float, float]] | str:
        """A tap's ray: (its index, its pixel), or why it is not taken."""
        with self.lock:
            if self.frame is None:
                return "upload a clip first"
            if len(self.taps) >= len(TAP_NAMES):
                return "all five points are tapped: undo one to tap it again"
            got = pixel_of_ray(self.frame, origin, direction)
            if isinstance(got, str):
                return got
            self.taps.append(got)
            self.version += 1
            index, version = len(self.taps) - 1, self.version
        self._draw(version)
        return index, got

    def undo(self) -> int:
        """The last tap taken back; how many are left."""
        with self.lock:
            if self.taps:
                self.taps.pop()
                self.version += 1
            left, version = len(self.taps), self.version
        self._draw(version)
        return left

    def snapshot(self) -> list[tuple[float, float]]:
        with self.lock:
            return list(self.taps)

    def _draw(self, version: int) -> None:
        with self.lock:
            if self.still is None:
                return
            still, taps, scale = self.still, list(self.taps), self.scale
        import cv2

        img = marked(still, taps, scale, next_words(len(taps)))
        # viser draws an image node's first row at its local -y (OpenCV's rows down),
        # and the board's local +y is up: the rows go in bottom first, and the frame
        # stands upright (checked in Chromium: tests/test_browser_measure.py).
        rgb = np.ascontiguousarray(cv2.cvtColor(img, cv2.COLOR_BGR2RGB)[::-1])
        with self.lock:
            # A drawing older than the one shown is dropped (callbacks run out of order).
            if version < self.drawn:
                return
            self.drawn = version
            self.image.image = rgb

    # -- a screen's camera
    def look(self, client) -> None:
        """Move this screen's camera square in front of the board, keeping its view to
        go back to."""
        with self.lock:
            frame = self.frame
        if frame is None or client is None:
            return
        cam = client.camera
        try:
            fov = float(cam.fov)
            aspect = cam.image_width / cam.image_height if cam.image_height > 0 else 1.0
            before = (np.array(cam.position), np.array(cam.look_at))
        except (AssertionError, AttributeError, ZeroDivisionError):
            fov, aspect, before = 0.9, 1.0, None
        if before is not None and float(np.linalg.norm(before[1] - BOARD_CENTRE_M)) < \
                BOARD_WIDTH_M * 4:
            before = None  # already at the board: keep the pitch view saved before
        with self.lock:
            if before is not None and client.client_id not in self.saved_views:
                self.saved_views[client.client_id] = before
        self.image.visible = True
        self._aim(client, frame, fov, aspect)
        with self.lock:
            watch = client.client_id not in self.watched
            self.watched.add(client.client_id)
        if watch:
            client.camera.on_update(lambda camera: self._hold(client))

    def _aim(self, client, frame: Frame, fov: float, aspect: float) -> None:
        eye, target = board_pose(frame, fov, aspect)
        cam = client.camera
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.position = eye
        cam.look_at = target

    def _hold(self, client) -> None:
        """A tapping screen's camera reported: the app's framing re-frames a screen on
        the pitch when its canvas changes size (the panel's text growing as it says
        the taps), so a screen still tapping whose camera is back on the pitch is
        aimed at the board again (at most twice a second)."""
        import time

        with self.lock:
            tapping = client.client_id in self.saved_views
            frame = self.frame
            last = self.relooked.get(client.client_id, 0.0)
        if not tapping or frame is None:
            return
        cam = client.camera
        try:
            away = float(np.linalg.norm(np.asarray(cam.look_at) - BOARD_CENTRE_M)) > \
                BOARD_WIDTH_M * 4
            fov = float(cam.fov)
            aspect = cam.image_width / cam.image_height if cam.image_height > 0 else 1.0
        except (AssertionError, AttributeError, ZeroDivisionError, TypeError):
            return
        now = time.monotonic()
        if not away or now - last < 0.5:
            return
        with self.lock:
            self.relooked[client.client_id] = now
        self._aim(client, frame, fov, aspect)

    def back(self, client) -> None:
        """This screen's camera back where it was before it tapped."""
        if client is None:
            return
        with self.lock:
            saved = self.saved_views.pop(client.client_id, None)
            nobody = not self.saved_views
        if saved is not None:
            client.camera.position, client.camera.look_at = saved
        if nobody:
            self.image.visible = False
