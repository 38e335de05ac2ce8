"""A renderer of free-kick clips made apart from the tracker (issue 31), so that no
test of `freekick measure` passes by matching its assumptions.

physics/measure/render.py draws the ball as a flat disc with a one-pixel ramp at its
edge, averaged over nine evenly spaced instants of a box exposure, and adds one
Gaussian noise field; the tracker was tuned on it. Here, instead:

- each pixel's cover is sampled on a grid of sub-pixels (SUPERSAMPLE per side);
- the ball is a lit sphere (a sun from a chosen side: Lambertian shading, so one
  side is darker than the other), its grey level and the sun's strength chosen;
- the exposure is a box or a triangle (a sensor's ramped gate), sampled at a chosen
  number of sub-frame instants with a random jitter, its length a chosen share of
  the frame interval;
- the noise is Gaussian read noise, shot noise (its variance growing with the
  signal) and a per-frame gain (exposure flicker), drawn afresh every frame;
- the grass is a coarse random texture and stripes across, the sky a gradient;
- the codec is H.264 (libx264 through imageio-ffmpeg's own FFmpeg, yuv420p, a
  chosen CRF), as a phone writes it; "mp4v" and "png" (lossless frames in an
  FFV1 .mkv) for comparison.

Only what a camera is stays shared with the project: a pinhole whose pixel (j, i)
spans [j, j + 1] x [i, i + 1] (physics/measure/camera.py's Camera for the pose),
and the model's own flight (physics/flight.py), which `freekick measure` fits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics.flight import simulate
from physics.kick import Kick
from physics.measure.camera import Camera
from physics.scenario import Scenario

SUPERSAMPLE = 4
POST_M = 0.12
EXPOSURES = ("box", "triangle")
CODECS = ("h264", "mp4v", "ffv1")


@dataclass(frozen=True)
class Look:
    """How an outside clip is filmed and lit."""

    fps: float = 60.0
    strike_s: float = 0.1
    duration_s: float = 1.3
    exposure_share: float = 0.5  # of the frame interval (0.5: a 180-degree shutter)
    exposure: str = "box"  # or "triangle"
    subframes: int = 24  # sub-frame instants sampled over the exposure
    read_noise: float = 4.0  # grey levels, Gaussian
    shot_noise: float = 0.0  # variance per grey level of signal (0.3: a phone in daylight)
    gain_sd: float = 0.0  # per-frame gain's standard deviation (0.02: 2 % flicker)
    codec: str = "h264"
    crf: int = 23  # H.264's constant rate factor (18 fine, 23 a phone's, 30 coarse)
    preset: str = "medium"  # libx264's speed against quality at that CRF
    ball_grey: float = 235.0
    sun: float = 0.35  # share of the ball's light from the sun's side (0: flat)
    sun_dir: tuple[float, float, float] = (-0.6, -0.5, -0.62)  # camera frame, toward it
    seed: int = 0

    def __post_init__(self) -> None:
        if self.exposure not in EXPOSURES or self.codec not in CODECS:
            raise ValueError(f"exposure one of {EXPOSURES}, codec one of {CODECS}")


@dataclass(frozen=True)
class Shot:
    """What an outside clip shows: the ball's centre at each frame's mid-exposure."""

    camera: Camera
    times_s: np.ndarray
    ball_m: np.ndarray
    ball_px: np.ndarray
    radius_px: np.ndarray
    frames: int


def path_of(scenario: Scenario, kick: Kick, strike_s: float):
    """Clip time -> ball centre (n, 3): at rest, the model's flight to the goal line,
    then slowed to a stop in the net within 0.15 s."""
    s = scenario.replace(wall=None, keeper=None)
    f = simulate(s, kick, after_grass=False)
    t, r, v = f.times_s, f.positions_m, f.velocities_mps
    past = np.nonzero(r[:, 0] <= 0.0)[0]
    end = int(past[0]) if len(past) else len(t) - 1
    t, r, v_end = t[: end + 1], r[: end + 1], v[end]
    rest = np.asarray(s.ball_position_m, dtype=np.float64)
    stop_s = 0.15

    def at(clip_t) -> np.ndarray:
        tf = np.ravel(np.asarray(clip_t, dtype=np.float64)) - strike_s
        out = np.empty((tf.size, 3))
        flown = np.clip(tf, 0.0, t[-1])
        for i in range(3):
            out[:, i] = np.interp(flown, t, r[:, i])
        after = np.clip(tf - t[-1], 0.0, stop_s)
        out += (after - after**2 / (2 * stop_s))[:, None] * v_end[None, :]
        out[tf <= 0] = rest
        return out

    return at


def _project(camera: Camera, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Its own pinhole: world -> camera (R (p - c)), then u = f x/z + cu."""
    local = (points - camera.position_m) @ camera.rotation.T
    z = local[:, 2]
    cu, cv = camera.centre_px
    f = camera.focal_px
    return np.column_stack([cu + f * local[:, 0] / z, cv + f * local[:, 1] / z]), z


def background(camera: Camera, scenario: Scenario, seed: int) -> np.ndarray:
    """Sky (a gradient), grass (stripes across, a coarse random texture), the goal's
    posts and bar drawn with their sub-pixel edges (float RGB, 0-255)."""
    import cv2

    w, h = camera.width_px, camera.height_px
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    cu, cv_ = camera.centre_px
    rays = np.stack([(u - cu) / camera.focal_px, (v - cv_) / camera.focal_px,
                     np.ones_like(u)], axis=-1) @ camera.rotation
    o = camera.position_m
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = -o[2] / rays[..., 2]
    ground = (rays[..., 2] < 0) & np.isfinite(dist) & (dist > 0)
    gy = o[1] + np.where(ground, dist, 0.0) * rays[..., 1]
    img = np.empty((h, w, 3), dtype=np.float32)
    up = np.clip(rays[..., 2] / np.linalg.norm(rays, axis=-1), 0.0, 1.0)[..., None]
    img[:] = np.array([170.0, 200.0, 235.0]) * (1 - up) + np.array([110.0, 150.0, 215.0]) * up
    stripe = (np.floor(gy / 4.0).astype(np.int64) % 2 == 0)[..., None]
    grass = np.where(stripe, np.array([70.0, 135.0, 55.0]), np.array([58.0, 120.0, 48.0]))
    rng = np.random.default_rng(seed + 999)
    coarse = cv2.resize(rng.normal(0, 6.0, (h // 8 + 1, w // 8 + 1)).astype(np.float32),
                        (w, h), interpolation=cv2.INTER_CUBIC)
    fine = rng.normal(0, 3.0, (h, w)).astype(np.float32)
    grass = grass + (coarse + fine)[..., None]
    img = np.where(ground[..., None], grass, img).astype(np.float32)
    half = scenario.goal_width_m / 2 + POST_M / 2
    top = scenario.goal_height_m + POST_M / 2
    big = np.zeros((h * SUPERSAMPLE, w * SUPERSAMPLE), dtype=np.uint8)
    for a, b in (((0, -half, 0), (0, -half, top)), ((0, half, 0), (0, half, top)),
                 ((0, -half - POST_M / 2, top), (0, half + POST_M / 2, top))):
        pts = np.array([a, b], dtype=np.float64)
        uv, z = _project(camera, pts)
        if np.any(z <= 0):
            continue
        thick = camera.focal_px * POST_M / float(z.mean())
        d = uv[1] - uv[0]
        n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-9) * thick / 2
        quad = np.array([uv[0] + n, uv[1] + n, uv[1] - n, uv[0] - n]) * SUPERSAMPLE
        cv2.fillConvexPoly(big, np.round(quad * 16).astype(np.int32), 255, cv2.LINE_8, 4)
    cover = cv2.resize(big.astype(np.float32) / 255, (w, h), interpolation=cv2.INTER_AREA)
    white = np.array([242.0, 242.0, 238.0], dtype=np.float32)
    return img * (1 - cover[..., None]) + white * cover[..., None]


def _weights(look: Look, rng) -> tuple[np.ndarray, np.ndarray]:
    """Sub-frame offsets (s, about mid-exposure) and their weights (sum 1)."""
    exp_s = look.exposure_share / look.fps
    n = look.subframes
    s = (np.arange(n) + rng.uniform(0.0, 1.0, n)) / n  # jittered, 0-1
    w = np.ones(n) if look.exposure == "box" else 1.0 - np.abs(2.0 * s - 1.0)
    return (s - 0.5) * exp_s, w / w.sum()


def _ball(frame: np.ndarray, camera: Camera, centres: np.ndarray, weights: np.ndarray,
          radius_m: float, look: Look) -> None:
    """The lit ball over the exposure, blended in place (float RGB)."""
    h, w = frame.shape[:2]
    uv, z = _project(camera, centres)
    ok = z > 0.3
    if not ok.any():
        return
    uv, z, weights = uv[ok], z[ok], weights[ok]
    r = camera.focal_px * radius_m / z
    pad = float(r.max()) + 2
    u0, u1 = max(0, int(uv[:, 0].min() - pad)), min(w, int(uv[:, 0].max() + pad) + 1)
    v0, v1 = max(0, int(uv[:, 1].min() - pad)), min(h, int(uv[:, 1].max() + pad) + 1)
    if u1 <= u0 or v1 <= v0:
        return
    ss = SUPERSAMPLE
    su = u0 + (np.arange((u1 - u0) * ss) + 0.5) / ss
    sv = v0 + (np.arange((v1 - v0) * ss) + 0.5) / ss
    light = np.asarray(look.sun_dir, dtype=np.float64)
    light /= np.linalg.norm(light)
    alpha = np.zeros((len(sv), len(su)))
    shade = np.zeros((len(sv), len(su)))
    for (cu, cv), rr, wt in zip(uv, r, weights, strict=True):
        dx = (su[None, :] - cu) / rr
        dy = (sv[:, None] - cv) / rr
        d2 = dx * dx + dy * dy
        inside = d2 < 1.0
        nz = -np.sqrt(np.clip(1.0 - d2, 0.0, 1.0))  # the sphere's normal, toward the camera
        lam = np.clip(dx * light[0] + dy * light[1] + nz * light[2], 0.0, 1.0)
        bright = (1.0 - look.sun) + look.sun * 1.6 * lam
        alpha += wt * inside
        shade += wt * inside * bright
    # Sub-pixels to pixels: the box average of each ss x ss block.
    ny, nx = v1 - v0, u1 - u0
    a = alpha.reshape(ny, ss, nx, ss).mean(axis=(1, 3))
    s = shade.reshape(ny, ss, nx, ss).mean(axis=(1, 3))
    colour = np.array([1.0, 1.0, 0.97]) * look.ball_grey
    patch = frame[v0:v1, u0:u1]
    frame[v0:v1, u0:u1] = patch * (1 - a[..., None]) + s[..., None] * colour


def render(scenario: Scenario, kick: Kick, camera: Camera, look: Look, path: Path) -> Shot:
    """Write the clip (path's suffix: .mp4 for h264 and mp4v, .mkv for ffv1)."""
    rng = np.random.default_rng(look.seed)
    at = path_of(scenario, kick, look.strike_s)
    base = background(camera, scenario, look.seed)
    n = int(math.floor(look.duration_s * look.fps))
    times = np.arange(n) / look.fps
    w, h = camera.width_px, camera.height_px
    writer = _writer(Path(path), look, w, h)
    try:
        for t_k in times:
            frame = base.copy()
            offsets, weights = _weights(look, rng)
            _ball(frame, camera, at(t_k + offsets), weights, scenario.ball_radius_m, look)
            if look.gain_sd:
                frame *= 1.0 + rng.normal(0.0, look.gain_sd)
            grain = rng.standard_normal(frame.shape, dtype=np.float32)
            if look.shot_noise:
                grain *= np.sqrt(look.read_noise**2 + look.shot_noise * np.clip(frame, 0, None))
            else:
                grain *= look.read_noise
            frame += grain
            writer(np.clip(frame + 0.5, 0, 255).astype(np.uint8))
    finally:
        writer(None)
    ball_m = at(times)
    uv, z = _project(camera, ball_m)
    return Shot(camera, times, ball_m, uv, camera.focal_px * scenario.ball_radius_m / z, n)


def _writer(path: Path, look: Look, w: int, h: int):
    """A function taking RGB frames, None to close."""
    if look.codec == "mp4v":
        import cv2

        vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), look.fps, (w, h))

        def send(frame):
            if frame is None:
                vw.release()
            else:
                vw.write(frame[..., ::-1].copy())
        return send
    import imageio_ffmpeg

    params = (["-crf", str(look.crf), "-preset", look.preset] if look.codec == "h264"
              else ["-level", "3"])
    gen = imageio_ffmpeg.write_frames(
        str(path), (w, h), fps=look.fps, codec="libx264" if look.codec == "h264" else "ffv1",
        pix_fmt_out="yuv420p", quality=None, macro_block_size=1, output_params=params,
        ffmpeg_log_level="error")
    gen.send(None)

    def send(frame):
        if frame is None:
            gen.close()
        else:
            gen.send(np.ascontiguousarray(frame))
    return send
