"""Decoding a clip and finding the ball in it, classically: background subtraction,
blobs, and a gate on where the ball can be next.

Background. Two stills: the first frame (the ball on its spot, nothing flying)
and the median of the last few frames (the ball gone from its spot, perhaps in
the net). A pixel counts as changed only where a frame differs from both, so the
ball's empty spot after the strike and the ball at rest in the net both vanish,
and only the ball in flight (and anything else that moves) remains.

Candidates. In every frame the changed pixels form blobs; each blob's centroid,
weighted by how much it changed, is a candidate, kept when its area suits a ball
(not the kicker's leg). Gate. From the rest spot on, the ball is the candidate
nearest where its last positions say it goes next (a constant acceleration in
the image); fit.py then re-gates every frame on the fitted model's own flight.

Two decoding passes, so that no clip is ever held in memory whole: the first
counts the frames and keeps the stills, the second finds the candidates.
"""

from __future__ import annotations

import math
import os
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics.measure import MeasureError, Stopped, streak

# Bounds of a clip (the CLI's and the app's): a free kick lasts about a second, so
# 20 s is plenty; 2400 frames is 20 s at 120 fps; 4K is the largest phone video.
MAX_DURATION_S = 20.0
MAX_FRAMES = 2400
MAX_SIDE_PX = 3840
MIN_SIDE_PX = 160
# Each side bounded is not enough: 3840 x 3840 is 1.3 GB for the five late frames
# and their median. A frame holds at most 4K's pixels, and a clip at most this
# many pixels in all (width x height x frames), checked from what the file
# declares before any decoding and again as it decodes: about 10 s of 4K at
# 30 fps, or of 1080p at 120 fps. The 2400 frames of 4K (19.9 billion)
# took 27 s to read and 180 s to measure on the shared machine.
MAX_FRAME_PX = 3840 * 2160
MAX_CLIP_PX = 2_500_000_000
# The tracker works on frames of at most this many pixels (1080p's): a larger frame
# (4K) is shrunk (OpenCV's INTER_AREA, a box average) as soon as it is decoded, so
# the stills, the differences and the blobs cost a quarter as much, and the pixels
# found are scaled back to the clip's own, where the taps and the camera are.
TRACK_MAX_PX = 1920 * 1080
# A clip that decodes to fewer frames than its file declares, by more than this
# share, was cut short (an unfinished copy or upload): the measurement says so.
CUT_SHARE = 0.02
# Below 24 fps the ball moves 1.2 m a frame near the foot and a 1 s flight gives
# too few points for five unknowns and the strike's time.
MIN_FPS = 24.0
MAX_FPS = 1000.0
MIN_FRAMES = 8
LATE_FRAMES = 5  # frames at the clip's end whose median is the second still
# A changed pixel differs from both stills by more than this many grey levels (or
# by the noise's level times NOISE_FACTOR, whichever is more).
MIN_THRESHOLD = 24.0
NOISE_FACTOR = 3.0
MAX_CANDIDATES = 12
# A ball's blob is at most this many times the area of the ball at rest (motion
# blur stretches it; a leg or a body is larger).
MAX_AREA_FACTOR = 8.0
# Fewer changed pixels than this are noise (a ball 2 px across, the smallest that
# can be followed, covers about 3).
MIN_BLOB_AREA_PX = 3
# The first point off the spot is a good part of a ball, not a speck.
START_AREA_FRACTION = 0.1
MISSED_FRAMES = 3  # frames in a row without the ball before its track ends


@dataclass(frozen=True)
class ClipInfo:
    """What a clip is: its size, rate and length, checked against the bounds."""

    width_px: int
    height_px: int
    fps: float
    frames: int
    declared_frames: int = 0  # what the file says it holds (0: it does not say)

    @property
    def cut_short(self) -> bool:
        """Fewer frames decoded than the file declares (by more than CUT_SHARE)."""
        return self.frames > 0 and self.declared_frames > self.frames * (1.0 + CUT_SHARE) + 1

    @property
    def duration_s(self) -> float:
        return self.frames / self.fps


@dataclass(frozen=True)
class Candidate:
    u_px: float
    v_px: float
    area_px: float
    # The blob's half-width across its motion: twice the square root of the smaller
    # eigenvalue of its weighted second moments (a disc of radius r has r^2 / 4
    # along any axis, and motion blur stretches only the other).
    radius_px: float = 0.0
    # The blob's bounding box (x0, y0, x1, y1) at the tracker's size, and the frame's
    # pixels round it (Crop): what the streak fit (streak.py) refines the centre on.
    box: tuple[int, int, int, int] = (0, 0, 0, 0)


@dataclass(frozen=True)
class Crop:
    """A frame's pixels round a candidate, at the tracker's size: its top left pixel."""

    x0: int
    y0: int
    image: np.ndarray  # BGR uint8


@dataclass(frozen=True)
class Detections:
    """Every frame's candidates, and the ball at rest as the stills show it."""

    info: ClipInfo
    first_frame: np.ndarray  # BGR uint8, at the tracker's size (tracker_size)
    candidates: tuple[tuple[Candidate, ...], ...]  # per frame
    rest_px: tuple[float, float]  # the ball at rest: its blob's centroid
    rest_radius_px: float  # from its blob's area
    threshold: float
    # The still background at the tracker's size: the first frame with the ball's
    # spot from the late still (streak.py fits the ball against it).
    background: np.ndarray | None = None
    crops: tuple[tuple[Crop | None, ...], ...] = ()  # per frame, per candidate
    scale: tuple[float, float] = (1.0, 1.0)  # the clip's pixels per tracker pixel
    light: tuple[float, float, float] | None = None  # toward the sun, from the ball at rest
    rest_rim_contrast: float = math.inf  # its weakest edge against the grass, grey levels


@dataclass(frozen=True)
class Track:
    """The ball through the frames: frame index and pixel of each detection."""

    frames: np.ndarray  # (n,) int
    uv_px: np.ndarray  # (n, 2)
    radius_px: np.ndarray  # (n,) the blob's radius across its motion; nan: not a whole ball

    def __post_init__(self) -> None:
        if self.uv_px.shape != (len(self.frames), 2) or self.radius_px.shape != (
                len(self.frames),):
            raise MeasureError("a track's pixels must be (n, 2) and its radii (n,) for n "
                               "frames")


def open_clip(path: Path, name: str | None = None):
    """An OpenCV capture of the clip, or a one-line MeasureError. name: the clip as
    the person knows it (the app's upload is kept under a name of the server's)."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise MeasureError(f"no video file at {name or path}")
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise MeasureError(f"{name or path.name} does not decode as a video (OpenCV's FFmpeg "
                           "cannot open it)")
    return cap


def quiet_ffmpeg() -> None:
    """FFmpeg's own lines ('[h264 @ 0x...] error while decoding') off stderr and the
    server's log: a clip that does not decode is said in one line of ours. OpenCV
    reads OPENCV_FFMPEG_LOGLEVEL once, when its FFmpeg backend starts (-8: quiet),
    so this runs when this module is imported, before any clip is opened or
    written; a value set by the person is kept."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")


quiet_ffmpeg()


def clip_info(cap, name: str) -> ClipInfo:
    import cv2

    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    w = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH) or 0)
    h = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT) or 0)
    if not math.isfinite(fps) or fps <= 0:
        raise MeasureError(f"{name} states no frame rate; cannot time the ball")
    if fps < MIN_FPS:
        raise MeasureError(f"{name} is {fps:g} fps; measuring a kick needs at least "
                           f"{MIN_FPS:g} fps (film at 30, 60 or 120)")
    if fps > MAX_FPS:
        raise MeasureError(f"{name} states {fps:g} fps; the most accepted is {MAX_FPS:g}")
    check_size(w, h, name)
    declared = cap.get(cv2.CAP_PROP_FRAME_COUNT)
    declared = int(declared) if math.isfinite(declared) and 0 < declared < 1e9 else 0
    check_budget(w, h, min(declared, frame_limit(fps)) if declared else 0, name)
    return ClipInfo(w, h, fps, 0, declared)


def check_size(w: int, h: int, name: str) -> None:
    if not (MIN_SIDE_PX <= min(w, h) and max(w, h) <= MAX_SIDE_PX):
        raise MeasureError(f"{name} is {w} x {h} px; a clip must be {MIN_SIDE_PX}-"
                           f"{MAX_SIDE_PX} px on each side")
    if w * h > MAX_FRAME_PX:
        raise MeasureError(f"{name} is {w} x {h} px ({w * h / 1e6:.1f} million a frame); the "
                           f"most is {MAX_FRAME_PX / 1e6:.1f} million (4K, 3840 x 2160)")


def frame_limit(fps: float) -> int:
    """The most frames a clip at this rate may hold (MAX_DURATION_S, MAX_FRAMES)."""
    return min(MAX_FRAMES, int(MAX_DURATION_S * fps))


def check_budget(w: int, h: int, frames: int, name: str) -> None:
    """Width x height x frames within MAX_CLIP_PX, before the frames are decoded."""
    if w * h * frames > MAX_CLIP_PX:
        most = MAX_CLIP_PX // (w * h)
        raise MeasureError(f"{name} is {frames} frames of {w} x {h} px, "
                           f"{w * h * frames / 1e9:.1f} billion pixels; the most read is "
                           f"{MAX_CLIP_PX / 1e9:.1f} billion ({most} frames at this size): "
                           "trim it to the kick, or film at a lower size")


def probe(path: Path, name: str | None = None) -> tuple[ClipInfo, np.ndarray]:
    """The clip's bounds from its header, and its first frame: one frame decoded, so
    the taps can be checked and the camera found before the whole clip is read."""
    name = name or Path(path).name
    cap = open_clip(path, name)
    try:
        info = clip_info(cap, name)
        ok, first = cap.read()
    finally:
        cap.release()
    if not ok or first is None:
        raise MeasureError(f"{name}: no frame decodes")
    if first.shape[:2] != (info.height_px, info.width_px):  # a rotated phone clip
        check_size(first.shape[1], first.shape[0], name)
        info = ClipInfo(first.shape[1], first.shape[0], info.fps, 0, info.declared_frames)
    return info, first


def tracker_size(width_px: int, height_px: int) -> tuple[int, int]:
    """The frame size the tracker works at: the clip's, or shrunk to TRACK_MAX_PX."""
    scale = min(1.0, math.sqrt(TRACK_MAX_PX / (width_px * height_px)))
    return max(1, round(width_px * scale)), max(1, round(height_px * scale))


def shrink(frame: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """frame at size (width, height), itself when it is that size already."""
    import cv2

    if (frame.shape[1], frame.shape[0]) == size:
        return frame
    return cv2.resize(frame, size, interpolation=cv2.INTER_AREA)


def read_stills(path: Path, cancel: Callable[[], bool] | None = None,
                name: str | None = None) -> tuple[ClipInfo, np.ndarray, np.ndarray]:
    """The first pass: the clip's bounds checked, its first frame and the median of
    its last frames, both at the tracker's size (tracker_size). cancel() true:
    Stopped, between two frames."""
    name = name or Path(path).name
    cap = open_clip(path, name)
    try:
        info = clip_info(cap, name)
        ok, first = cap.read()
        if not ok or first is None:
            raise MeasureError(f"{name}: no frame decodes")
        if first.shape[:2] != (info.height_px, info.width_px):
            # The container's size and the decoded one differ (a rotated phone clip).
            check_size(first.shape[1], first.shape[0], name)
            info = ClipInfo(first.shape[1], first.shape[0], info.fps, 0, info.declared_frames)
        size = tracker_size(info.width_px, info.height_px)
        small_first = shrink(first, size)
        late: deque[np.ndarray] = deque([small_first], maxlen=LATE_FRAMES)
        n = 1
        limit = frame_limit(info.fps)
        while True:
            if cancel is not None and cancel():
                raise Stopped("stopped")
            ok, frame = cap.read()
            if not ok or frame is None:
                break
            n += 1
            if n > limit:
                raise MeasureError(f"{name} runs over {limit} frames "
                                   f"({MAX_DURATION_S:g} s, at most {MAX_FRAMES} frames): "
                                   "trim it to the kick")
            if frame.shape != first.shape:
                raise MeasureError(f"{name} changes its frame size at frame {n} "
                                   f"({frame.shape[1]} x {frame.shape[0]} px after "
                                   f"{first.shape[1]} x {first.shape[0]})")
            check_budget(info.width_px, info.height_px, n, name)  # a file that lied
            late.append(shrink(frame, size))
    finally:
        cap.release()
    if n < MIN_FRAMES:
        raise MeasureError(f"{name} has {n} frames; at least {MIN_FRAMES} are needed")
    still = np.median(np.stack(late), axis=0).astype(np.uint8)
    return ClipInfo(info.width_px, info.height_px, info.fps, n, info.declared_frames), \
        small_first, still


def changed(frame: np.ndarray, first: np.ndarray, late: np.ndarray) -> np.ndarray:
    """How much each pixel differs from both stills (the smaller, max over colours)."""
    import cv2

    return cv2.min(channel_max(cv2.absdiff(frame, first)),
                   channel_max(cv2.absdiff(frame, late)))


def channel_max(image: np.ndarray) -> np.ndarray:
    """The largest of a BGR image's three values at each pixel (OpenCV's, many times
    faster than numpy's max over the last axis)."""
    import cv2

    b, g, r = cv2.split(image)
    return cv2.max(cv2.max(b, g), r)


def blobs(diff: np.ndarray, threshold: float, max_area_px: float) -> tuple[Candidate, ...]:
    """The blobs of changed pixels, as weighted centroids, largest first."""
    import cv2

    mask = (diff > threshold).astype(np.uint8)
    # Only the box around the changed pixels (the ball's few hundred, in most frames):
    # labelling the whole frame was the tracker's largest cost.
    x0, y0, bw, bh = cv2.boundingRect(mask)
    if bw == 0 or bh == 0:
        return ()
    diff = diff[y0:y0 + bh, x0:x0 + bw]
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask[y0:y0 + bh, x0:x0 + bw],
                                                           connectivity=8)
    out = []
    order = np.argsort(-stats[1:, cv2.CC_STAT_AREA]) + 1
    for i in order[: 4 * MAX_CANDIDATES]:
        area = float(stats[i, cv2.CC_STAT_AREA])
        if area > max_area_px or area < MIN_BLOB_AREA_PX:
            continue
        x, y = stats[i, cv2.CC_STAT_LEFT], stats[i, cv2.CC_STAT_TOP]
        w, h = stats[i, cv2.CC_STAT_WIDTH], stats[i, cv2.CC_STAT_HEIGHT]
        sub = labels[y:y + h, x:x + w] == i
        # Each pixel weighs by how much of the ball it holds, saturating at twice
        # the threshold: weighing by the raw difference would pull a ball half
        # against the sky (little contrast) and half against the grass (much)
        # towards the grass, by pixels.
        weight = np.where(sub, np.clip((diff[y:y + h, x:x + w].astype(np.float64)
                                        - threshold / 2) / (1.5 * threshold), 0.0, 1.0), 0.0)
        total = weight.sum()
        if total <= 0:
            continue
        ys, xs = np.mgrid[y:y + h, x:x + w]
        mu_x = float((weight * xs).sum() / total)
        mu_y = float((weight * ys).sum() / total)
        dx, dy = xs - mu_x, ys - mu_y
        cxx = float((weight * dx * dx).sum() / total)
        cyy = float((weight * dy * dy).sum() / total)
        cxy = float((weight * dx * dy).sum() / total)
        minor = 0.5 * (cxx + cyy) - math.sqrt(max(0.25 * (cxx - cyy) ** 2 + cxy * cxy, 0.0))
        # +0.5: a pixel's centre, the convention of the camera model; + the box's corner.
        out.append(Candidate(mu_x + 0.5 + x0, mu_y + 0.5 + y0, area,
                             2.0 * math.sqrt(max(minor, 0.0)),
                             (int(x + x0), int(y + y0), int(x + x0 + w), int(y + y0 + h))))
        if len(out) >= MAX_CANDIDATES:
            break
    return tuple(out)


def ball_at_rest(first: np.ndarray, late: np.ndarray, ball_px, threshold: float
                 ) -> tuple[tuple[float, float], float, streak.Streak | None]:
    """The ball on its spot: the blob of the first frame against the late still
    nearest the tapped pixel; its centre and radius (fitted, or the centroid and
    the radius from its area), and its streak fit (the light's direction its shading
    shows, its weakest edge's contrast), if it fits."""
    import cv2

    diff = channel_max(cv2.absdiff(first, late))
    mask = (diff > threshold).astype(np.uint8)
    n, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
    u, v = ball_px
    best, best_d = None, math.inf
    for i in range(1, n):
        area = stats[i, cv2.CC_STAT_AREA]
        r = math.sqrt(area / math.pi)
        d = math.hypot(cents[i][0] + 0.5 - u, cents[i][1] + 0.5 - v)
        if d <= max(3.0 * r, 6.0) and d < best_d:
            best, best_d = i, d
    if best is None:
        raise MeasureError(f"no ball found at ({u:g}, {v:g}) px: the first frame shows nothing "
                           "there that leaves its spot by the clip's end (tap the ball's "
                           "centre at rest; the clip must run until it has gone)")
    # The area from how much each pixel changed against the ball's full contrast, so
    # that an edge pixel the ball half covers counts half (a thresholded area is
    # about half a pixel too wide in radius).
    x, y = stats[best, cv2.CC_STAT_LEFT], stats[best, cv2.CC_STAT_TOP]
    w, h = stats[best, cv2.CC_STAT_WIDTH], stats[best, cv2.CC_STAT_HEIGHT]
    x0, y0 = max(0, x - 2), max(0, y - 2)
    x1, y1 = min(diff.shape[1], x + w + 2), min(diff.shape[0], y + h + 2)
    inside = labels[y0:y1, x0:x1] == best
    grown = cv2.dilate(inside.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    sub = diff[y0:y1, x0:x1].astype(np.float64)
    contrast = float(np.percentile(sub[inside], 75))
    noise_floor = threshold / NOISE_FACTOR
    cover = np.clip((sub - noise_floor) / max(contrast - noise_floor, 1.0), 0.0, 1.0)
    area = float(cover[grown].sum())
    centre = (float(cents[best][0]) + 0.5, float(cents[best][1]) + 0.5)
    radius = math.sqrt(area / math.pi)
    # Then the fitted disc (streak.py, no blur) against the late still: the centre and
    # radius of a lit ball whose dim side the threshold loses.
    fitted = streak.fit(first, late, centre[0], centre[1], radius, still=True)
    if fitted is not None and math.hypot(fitted.u_px - centre[0], fitted.v_px - centre[1]) \
            < radius and 0.7 * radius < fitted.radius_px < 1.4 * radius:
        return (fitted.u_px, fitted.v_px), fitted.radius_px, fitted
    return centre, radius, None


def detect(path: Path, ball_px, cancel: Callable[[], bool] | None = None,
           name: str | None = None) -> Detections:
    """Both passes: the stills, the ball at rest, then every frame's candidates.
    cancel() true: Stopped, between two frames."""
    info, first, late = read_stills(path, cancel, name)
    u, v = ball_px
    if not (0 <= u <= info.width_px and 0 <= v <= info.height_px):
        raise MeasureError(f"the ball ({u:g}, {v:g}) px lies outside the {info.width_px} x "
                           f"{info.height_px} px frame")
    # The stills are at the tracker's size; sx, sy take its pixels to the clip's.
    size = (first.shape[1], first.shape[0])
    sx, sy = info.width_px / size[0], info.height_px / size[1]
    cap = open_clip(path, name)
    try:
        ok, frame0 = cap.read()
        ok, frame1 = cap.read()
        if not ok or frame1 is None:
            raise MeasureError(f"{name or Path(path).name}: the second frame does not decode")
        full = frame1.shape
        frame1 = shrink(frame1, size)
        # The noise's level: a frame before the strike against the first (the ball's
        # own pixels, if it has already left, are well under 1 % of the frame).
        noise = float(np.percentile(changed(frame1, first, late), 99.0))
        threshold = max(MIN_THRESHOLD, NOISE_FACTOR * noise)
        rest_small, rest_r_small, rest_fit = ball_at_rest(first, late, (u / sx, v / sy),
                                                          threshold)
        max_area = MAX_AREA_FACTOR * math.pi * max(rest_r_small, 2.0) ** 2

        background = still_background(first, late, rest_small, rest_r_small)

        def found(frame: np.ndarray) -> tuple[Candidate, ...]:
            cands = blobs(changed(frame, first, late), threshold, max_area)
            crops.append(tuple(crop_round(frame, c) for c in cands))
            if sx == sy == 1.0:
                return cands
            # Edge coordinates (a pixel's centre at +0.5) scale as the frame does.
            return tuple(Candidate(c.u_px * sx, c.v_px * sy, c.area_px * sx * sy,
                                   c.radius_px * math.sqrt(sx * sy), c.box) for c in cands)

        crops: list[tuple[Crop | None, ...]] = [()]
        per_frame = [(), found(frame1)]
        for _ in range(2, info.frames):
            if cancel is not None and cancel():
                raise Stopped("stopped")
            ok, frame = cap.read()
            if not ok or frame is None or frame.shape != full:
                break
            per_frame.append(found(shrink(frame, size)))
    finally:
        cap.release()
    rest_px = (rest_small[0] * sx, rest_small[1] * sy)
    return Detections(info, first, tuple(per_frame), rest_px,
                      rest_r_small * math.sqrt(sx * sy), threshold, background, tuple(crops),
                      (sx, sy), None if rest_fit is None else rest_fit.light,
                      math.inf if rest_fit is None else rest_fit.rim_contrast)


def still_background(first: np.ndarray, late: np.ndarray, rest_px, rest_r: float
                     ) -> np.ndarray:
    """The scene without the ball: the first frame, but round the ball's spot the late
    still (the ball gone from it)."""
    import cv2

    out = first.copy()
    mask = np.zeros(first.shape[:2], dtype=np.uint8)
    cv2.circle(mask, (int(round(rest_px[0] - 0.5)), int(round(rest_px[1] - 0.5))),
               int(math.ceil(1.6 * rest_r + 3)), 1, -1)
    out[mask.astype(bool)] = late[mask.astype(bool)]
    return out


def crop_round(frame: np.ndarray, c: Candidate) -> Crop | None:
    """The frame's pixels round a candidate's blob, with a margin for the ball's dim
    edges that the threshold lost and the background beside it."""
    x0, y0, x1, y1 = c.box
    if x1 <= x0 or y1 <= y0:
        return None
    pad = int(math.ceil(5 + 0.8 * max(c.radius_px, 1.5)))
    h, w = frame.shape[:2]
    x0, y0 = max(0, x0 - pad), max(0, y0 - pad)
    x1, y1 = min(w, x1 + pad), min(h, y1 + pad)
    if (x1 - x0) > streak.MAX_CROP_PX or (y1 - y0) > streak.MAX_CROP_PX:
        return None  # not a ball's blob (a leg, a body): the centroid stands
    return Crop(x0, y0, frame[y0:y1, x0:x1].copy())


def follow(det: Detections) -> Track:
    """The ball from its spot onwards, each frame's candidate nearest where the last
    few positions say it goes next."""
    rest = np.array(det.rest_px)
    r0 = det.rest_radius_px
    longer = max(det.info.width_px, det.info.height_px)
    start_gate = max(6.0 * r0, 0.15 * longer)
    points: list[tuple[int, np.ndarray]] = []
    missed = 0
    for k, cands in enumerate(det.candidates):
        if not cands:
            if points:
                missed += 1
                if missed > MISSED_FRAMES:
                    break
            continue
        uv = np.array([[c.u_px, c.v_px] for c in cands])
        if not points:
            d = np.linalg.norm(uv - rest, axis=1)
            big = np.array([c.area_px for c in cands]) >= START_AREA_FRACTION * math.pi * r0**2
            # Off the spot (a blob still overlapping it is biased) but near it.
            ok = (d > 1.5 * r0) & (d < start_gate) & big
            if not ok.any():
                continue
            i = int(np.argmin(np.where(ok, d, np.inf)))
            points.append((k, uv[i], math.nan))  # a ball still leaving its spot
            continue
        pred, gate = _predict(points, k, rest, r0, longer)
        gate += 4.0 * missed  # the longer it is lost, the wider to look
        picked = pick(cands, pred, gate)
        if picked is not None:
            points.append((k, *picked))
            missed = 0
        else:
            missed += 1
            if missed > MISSED_FRAMES:
                break
    if not points:
        raise MeasureError("no ball found in flight: nothing leaves the tapped spot (check the "
                           "ball's pixel, and that the clip shows the kick)")
    frames = np.array([p[0] for p in points], dtype=np.int64)
    return Track(frames, np.array([p[1] for p in points]), np.array([p[2] for p in points]))


def pick(cands: tuple[Candidate, ...], pred: np.ndarray, gate: float
         ) -> tuple[np.ndarray, float] | None:
    """The candidate nearest the prediction within the gate, merged with the blobs
    beside it (a ball in front of a white post or bar shows as two pieces), and its
    radius (nan for pieces merged: not a whole ball's)."""
    if not cands:
        return None
    uv = np.array([[c.u_px, c.v_px] for c in cands])
    area = np.array([c.area_px for c in cands])
    d = np.linalg.norm(uv - pred, axis=1)
    i = int(np.argmin(d))
    if d[i] > gate:
        return None
    reach = 2.5 * math.sqrt(float(area.max()) / math.pi) + 2.0
    near = (np.linalg.norm(uv - uv[i], axis=1) <= reach) & (d <= gate + reach)
    radius = cands[i].radius_px if near.sum() == 1 else math.nan
    return (uv[near] * area[near, None]).sum(axis=0) / area[near].sum(), radius


def _predict(points, k: int, rest: np.ndarray, r0: float, longer: int
             ) -> tuple[np.ndarray, float]:
    """Where the ball should be at frame k, and how far from it to look."""
    ks = np.array([p[0] for p in points[-5:]], dtype=np.float64)
    uv = np.array([p[1] for p in points[-5:]])
    if len(points) == 1:
        # One point: it left the spot this way; it goes on at about that speed.
        step = uv[-1] - rest
        return uv[-1] + step * (k - ks[-1]), max(0.6 * float(np.linalg.norm(step)) * (
            k - ks[-1]), 4.0 * r0, 0.05 * longer)
    deg = 2 if len(points) >= 5 else 1
    pred = np.array([np.polyval(np.polyfit(ks, uv[:, j], deg), k) for j in range(2)])
    step = float(np.linalg.norm(uv[-1] - uv[-2])) / max(ks[-1] - ks[-2], 1.0)
    # Near the foot the first points are the least sure (the blob still overlaps
    # the spot): a wide gate; further on, half a step or a ball's radius.
    gate = max(6.0, 0.5 * step * (k - ks[-1]), 2.0 * r0 if len(points) < 5 else 0.5 * r0)
    return pred, gate
