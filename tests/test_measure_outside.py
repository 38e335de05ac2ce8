"""`freekick measure` on clips rendered apart from the tracker (tests/outside_render.py,
issue 31): a lit ball, a box or triangular exposure sampled at jittered instants,
read and shot noise drawn afresh each frame, a per-frame gain, H.264 at 60 fps,
1280 x 720, filmed from behind the ball. The driven kick, the curler and the dipper
come back within 3 % in speed and a degree in launch and direction, their standard
errors cover the truth, and the streak fit finds a lit, blurred ball's centre where
a thresholded centroid does not. docs/measure.md has the table against each
condition (benchmarks/measure_outside.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from benchmarks.measure_outside import KICKS, PHONE, scenario_at, true_bend
from physics.kick import from_launch_terms
from physics.measure import streak
from physics.measure.camera import Taps, goal_corners_m
from physics.measure.fit import MAX_SPIN_SE_RPM, measure_clip
from physics.measure.render import tripod_camera
from physics.measure.track import blobs

outside = pytest.importorskip("tests.outside_render")
pytest.importorskip("imageio_ffmpeg", reason="H.264 is written by imageio-ffmpeg's FFmpeg")

# (kick, look): the phone's look for the three kicks, then two it was not tuned on.
CASES = [
    (0, PHONE), (1, PHONE), (2, PHONE),
    (2, dataclasses.replace(PHONE, exposure="triangle", exposure_share=1.0, subframes=32,
                            read_noise=10.0, crf=28)),
    (1, dataclasses.replace(PHONE, sun=0.6, sun_dir=(0.6, -0.5, -0.62), ball_grey=215.0)),
]
IDS = ["driven", "curler", "dipper", "dipper-triangle-noisy-crf28", "curler-strong-sun-right"]


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    folder = tmp_path_factory.mktemp("outside")
    out = []
    for i, (k, look) in enumerate(CASES):
        name, spot, terms = KICKS[k]
        s = scenario_at(spot)
        kick = from_launch_terms(terms, s.ball_position_m, s.target_m)
        camera = tripod_camera(s, 0.0, 1280, 720, 60.0)
        path = folder / f"case{i}.mp4"
        outside.render(s, kick, camera, dataclasses.replace(look, seed=31 + i, preset="fast"),
                       path)
        world = np.vstack([goal_corners_m(s.goal_width_m, s.goal_height_m),
                           np.array(s.ball_position_m)[None, :]])
        uv, _ = camera.project(world)
        uv = uv + np.random.default_rng(i).normal(0.0, 0.5, uv.shape)  # taps half a px off
        m = measure_clip(path, Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4])), s)
        out.append((s, terms, m))
    return out


@pytest.mark.parametrize("case", range(len(CASES)), ids=IDS)
def test_speed_within_3_percent_and_launch_and_direction_within_a_degree(measured, case):
    _, terms, m = measured[case]
    assert abs(m.terms.speed_mps / terms.speed_mps - 1.0) <= 0.03
    assert abs(m.terms.launch_deg - terms.launch_deg) <= 1.0
    assert abs(m.terms.azimuth_deg - terms.azimuth_deg) <= 1.0
    assert m.residual_px < 1.0  # the streaks fit the flight to under a pixel


def test_the_standard_errors_cover_the_truth(measured):
    inside = total = 0
    for s, terms, m in measured:
        pairs = [(m.terms.speed_mps - terms.speed_mps, m.se["speed_mps"]),
                 (m.terms.launch_deg - terms.launch_deg, m.se["launch_deg"]),
                 (m.terms.azimuth_deg - terms.azimuth_deg, m.se["azimuth_deg"]),
                 (m.bend_left_m - true_bend(s, terms), m.se["bend_left_m"])]
        if m.spin_measurable:
            pairs.append((m.terms.spin_rpm - terms.spin_rpm, m.se["spin_rpm"]))
        for err, se in pairs:
            assert 0 < se < math.inf
            inside += abs(err) <= 2.0 * se
            total += 1
    # About 95 % within two standard errors; 22 or more of 25 (the benchmark's 24
    # conditions: docs/measure.md).
    assert inside >= math.floor(0.88 * total), f"{inside} of {total} within two SE"
    # And not by being vast: the speed's is within 4 % on every clip.
    assert all(m.se["speed_mps"] < 0.04 * t.speed_mps for _, t, m in measured)


def test_every_measurement_says_what_its_standard_errors_do_not_hold(measured):
    for i, (_, _, m) in enumerate(measured):
        assert m.limits[0].startswith("blur, noise, light and compression: expect up to 3 %")
        # The strong sun from the side leaves the ball's shaded half as dark as the grass:
        # said so; the phone's sunlit ball is not.
        shaded = any("shaded side" in line for line in m.limits)
        assert shaded == (IDS[i] == "curler-strong-sun-right"), (IDS[i], m.limits)


def test_spin_is_measured_or_said_not_measurable(measured):
    for _, _, m in measured:
        words = m.words()
        if m.spin_measurable:
            assert m.se["spin_rpm"] <= MAX_SPIN_SE_RPM
            assert f"spin {m.terms.spin_rpm:.0f} rpm (give or take" in words
        else:
            assert "spin not measurable from this clip" in words
    _, _, m = measured[0]
    loose = dataclasses.replace(m, se={**m.se, "spin_rpm": 2 * MAX_SPIN_SE_RPM})
    assert not loose.spin_measurable
    assert "spin not measurable from this clip (give or take 300 rpm" in loose.words()
    assert loose.to_json()["spin_measurable"] is False


def lit_ball_frame(u, v, r, du, dv, look, size=(96, 128)):
    """A frame of the outside renderer's lit, blurred ball on grass, and its background."""
    import cv2

    rng = np.random.default_rng(5)
    h, w = size
    bg = np.zeros((h, w, 3), np.float32) + np.array([55, 125, 68], np.float32)  # BGR grass
    bg += cv2.GaussianBlur(rng.normal(0, 6, (h, w)).astype(np.float32), (0, 0), 2)[..., None]
    frame = bg.copy()
    # The renderer draws in RGB: the ball's centres over its exposure, its weights.
    offsets = (np.arange(look.subframes) + 0.5) / look.subframes - 0.5
    weights = np.ones_like(offsets) if look.exposure == "box" else 1 - np.abs(2 * offsets)
    centres = np.column_stack([u + offsets * du, v + offsets * dv])
    cam = tripod_camera(scenario_at((20.0, 0.0)), 0.0, w, h, 60.0)
    # Through the renderer's own drawing: world points straight in front of its camera.
    depth = cam.focal_px * 0.11 / r
    rays = np.column_stack([(centres[:, 0] - w / 2) / cam.focal_px,
                            (centres[:, 1] - h / 2) / cam.focal_px, np.ones(len(centres))])
    world = (rays * depth) @ cam.rotation + cam.position_m
    outside._ball(frame, cam, world, weights / weights.sum(), 0.11, look)

    def noisy(img):
        return np.clip(img + rng.normal(0, 4, img.shape), 0, 255).astype(np.uint8)

    return noisy(frame), noisy(bg)


@pytest.mark.parametrize("exposure, sun", [("box", 0.0), ("box", 0.35), ("triangle", 0.35)])
def test_the_streak_fit_finds_a_lit_blurred_ball_where_the_centroid_does_not(exposure, sun):
    look = dataclasses.replace(PHONE, exposure=exposure, sun=sun, subframes=32)
    u, v, r, du, dv = 64.3, 47.6, 7.2, 11.0, -6.0
    frame, bg = lit_ball_frame(u, v, r, du, dv, look)
    import cv2

    diff = np.max(cv2.absdiff(frame, bg), axis=2)
    blob = blobs(diff, 24.0, 1e4)[0]
    got = streak.fit(frame, bg, blob.u_px, blob.v_px, blob.radius_px, 0.5 * du, 0.5 * dv,
                     light=(-0.6, -0.5, -0.62) if sun else None)
    assert got is not None
    # The fit: within a fifth of a pixel and 4 % of the radius, and it says so.
    assert math.hypot(got.u_px - u, got.v_px - v) < 0.2
    assert abs(got.radius_px / r - 1.0) < 0.04
    assert got.se_px < 0.2
    if sun:
        # The threshold's blob of a sunlit ball: weighted to its bright side, its
        # centroid some half a pixel off toward the sun, where the fit is within 0.1.
        off_blob = math.hypot(blob.u_px - u, blob.v_px - v)
        assert off_blob > 0.3 and off_blob > 3.0 * math.hypot(got.u_px - u, got.v_px - v)
