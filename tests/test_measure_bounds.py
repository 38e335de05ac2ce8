"""Issue 30: a measurement judged before it is shown, and a video job bounded. Taps
that cannot be a goal are refused before a frame is decoded; a clip over the pixel
budget is refused from its header; a clip of repeated frames is refused with its
true rate; a fit far off its track, with a lens no phone has, pinned at its search
box's edge, or with a speed less sure than a quarter of itself is refused; a clip
cut short says so; a measurement stops when asked. The clips are small (480 x 270)
and rendered under tmp_path."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main
from physics.kick import LaunchTerms, from_launch_terms
from physics.measure import MeasureError, Stopped, track
from physics.measure.camera import Taps, goal_corners_m
from physics.measure.fit import judge, measure_clip
from physics.measure.render import ClipSpec, render_clip, tripod_camera
from physics.scenario import load

SCENARIO = load("default").replace(ball_position_m=(22.0, 0.0, 0.11))


def taps_for(camera) -> Taps:
    world = np.vstack([goal_corners_m(SCENARIO.goal_width_m, SCENARIO.goal_height_m),
                       np.array(SCENARIO.ball_position_m)[None, :]])
    uv, _ = camera.project(world)
    return Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4]))


def clip(folder, codec="MJPG", fps=60.0, name="kick"):
    kick = from_launch_terms(LaunchTerms(27.0, 14.0, 0.0, 500.0, 60.0),
                             SCENARIO.ball_position_m, SCENARIO.target_m)
    camera = tripod_camera(SCENARIO, 0.0, 480, 270, 60.0)
    path = folder / (name + (".avi" if codec == "MJPG" else ".mp4"))
    render_clip(SCENARIO, kick, camera, ClipSpec(fps=fps, strike_s=0.15, duration_s=1.3,
                                                 codec=codec, quality=95), path)
    return path, taps_for(camera)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """One small clip and its measurement."""
    path, taps = clip(tmp_path_factory.mktemp("clip"))
    return path, taps, measure_clip(path, taps, SCENARIO)


REAL_CAPTURE = cv2.VideoCapture


class CountingCapture:
    """cv2.VideoCapture that counts the frames decoded through it."""

    reads = 0

    def __init__(self, *args):
        self.cap = REAL_CAPTURE(*args)

    def read(self):
        CountingCapture.reads += 1
        return self.cap.read()

    def __getattr__(self, name):
        return getattr(self.cap, name)


@pytest.fixture
def counted(monkeypatch):
    CountingCapture.reads = 0
    monkeypatch.setattr(cv2, "VideoCapture", CountingCapture)
    return CountingCapture


# ------------------------------------------------------------------ before decoding

@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(a=st.tuples(st.floats(0, 470), st.floats(0, 260)),
       d=st.tuples(st.floats(-1, 1), st.floats(-1, 1)).filter(lambda d: math.hypot(*d) > 0.1),
       ts=st.lists(st.floats(0, 1), min_size=4, max_size=4, unique=True),
       ball=st.tuples(st.floats(0, 480), st.floats(0, 270)))
def test_corners_in_a_line_are_refused_before_a_frame_is_decoded(tmp_path, counted, a, d,
                                                                 ts, ball):
    corners = tuple((a[0] + 200 * t * d[0], a[1] + 200 * t * d[1]) for t in ts)
    with pytest.raises(MeasureError, match="goal"):
        measure_clip(tmp_path / "never-read.mp4", Taps(corners, ball), SCENARIO)
    assert counted.reads == 0


def test_taps_not_seen_from_the_front_are_refused_in_the_cli_before_the_clip(tmp_path,
                                                                            capsys):
    missing = str(tmp_path / "not-there.mp4")  # never opened: the taps are said first
    for corners, ball, words in (
            ("100,200;200,200;300,200;400,200", "250,250", "do not make a goal"),
            ("100,100;100,200;300,200;300,100", "200,250", "foot must be below its top"),
            ("300,200;300,100;100,100;100,200", "200,250", "left post must be left"),
            ("100,200;100,100;300,100;300,200", "200,50", "above the crossbar")):
        code = main(["measure", missing, "--corners", corners, "--ball-px", ball])
        err = capsys.readouterr().err
        assert code == 2 and words in err and err.count("\n") == 1, err
        assert "no video file" not in err


def test_a_negative_first_corner_is_a_value_not_a_flag(tmp_path, capsys):
    code = main(["measure", str(tmp_path / "x.mp4"), "--corners",
                 "-5,200;-5,100;300,100;300,200", "--ball-px", "150,250"])
    err = capsys.readouterr().err
    assert code == 2 and "expected one argument" not in err
    assert "corner 1 (-5, 200) px lies outside" in err or "no video file" in err, err


def test_a_frame_over_4k_pixels_and_a_clip_over_the_budget_are_refused(tmp_path, counted,
                                                                       monkeypatch):
    track.check_size(3840, 2160, "a.mp4")
    track.check_size(2160, 3840, "a.mp4")
    with pytest.raises(MeasureError, match="14.7 million a frame"):
        track.check_size(3840, 3840, "a.mp4")
    with pytest.raises(MeasureError, match="19.9 billion pixels"):
        track.check_budget(3840, 2160, 2400, "a.mp4")
    path, taps = clip(tmp_path)  # 78 frames of 480 x 270
    CountingCapture.reads = 0
    monkeypatch.setattr(track, "MAX_CLIP_PX", 480 * 270 * 50)
    with pytest.raises(MeasureError, match="78 frames of 480 x 270 px.*50 frames at this size"):
        measure_clip(path, taps, SCENARIO)
    assert CountingCapture.reads == 0  # from the header: nothing decoded


# ------------------------------------------------------------------ the fit judged

def test_a_clip_of_repeated_frames_is_refused_with_its_true_rate(tmp_path, small):
    path, taps, _ = small
    cap = cv2.VideoCapture(str(path))
    repeated = tmp_path / "retimed.avi"
    out = cv2.VideoWriter(str(repeated), cv2.VideoWriter_fourcc(*"MJPG"), 240.0, (480, 270))
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        for _ in range(4):  # 60 fps shown as 240: each frame four times
            out.write(frame)
    out.release()
    cap.release()
    with pytest.raises(MeasureError, match=r"repeats its frames .* states 240 fps but was "
                                           r"filmed at about (5[5-9]|6[0-5])\b"):
        measure_clip(repeated, taps, SCENARIO)


def test_the_small_clip_measures_and_passes_the_judge(small):
    _, _, m = small
    # 480 x 270 is coarse (tests/test_measure.py checks the accuracy at 720p): the
    # kick is a kick's, and its track fits.
    assert abs(m.terms.speed_mps - 27.0) < 0.15 * 27.0 and m.residual_px < 2.0
    judge(m)  # what passes stays passing
    assert not any("cut short" in n for n in m.notes)


@pytest.mark.parametrize("change, words", [
    (dict(residual_px=97.5), "does not fit a flight: 98 px off"),
    (dict(tap_residual_px=12.0), "the taps fit the camera to 12 px"),
    (dict(terms=LaunchTerms(50.0, 14.0, 0.0, 500.0, 60.0)), "edge of what a kick can be "
                                                            r"\(speed 50 m/s\)"),
    (dict(terms=LaunchTerms(27.0, 60.0, 0.0, 500.0, 60.0)), r"\(launch 60 deg\)"),
    (dict(terms=LaunchTerms(27.0, 14.0, 0.0, 1500.0, 0.0)), r"\(backspin 1500 rpm\)"),
])
def test_a_fit_that_is_no_kick_is_refused(small, change, words):
    _, _, m = small
    with pytest.raises(MeasureError, match=words):
        judge(dataclasses.replace(m, **change))


def test_a_lens_no_phone_has_and_an_unsure_speed_are_refused(small):
    _, _, m = small
    wide = dataclasses.replace(m.camera, focal_px=480 / (2 * math.tan(math.radians(156.7 / 2))))
    with pytest.raises(MeasureError, match="lens of 157 degrees"):
        judge(dataclasses.replace(m, camera=wide))
    with pytest.raises(MeasureError, match="give or take 2381"):
        judge(dataclasses.replace(m, se={**m.se, "speed_mps": 2381 / 3.6}))


# ------------------------------------------------------------------ cut short, stopped

def test_a_clip_cut_short_says_so_and_ffmpeg_stays_quiet(tmp_path, capfd):
    path, taps = clip(tmp_path, name="whole")
    data = path.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: int(len(data) * 0.93)])  # the index and the last frames gone
    m = measure_clip(cut, taps, SCENARIO)
    assert any("cut short" in n for n in m.notes), m.notes
    err = capfd.readouterr().err
    assert "@ 0x" not in err  # FFmpeg's own '[mjpeg @ 0x...]' lines


def test_a_measurement_stops_when_asked(small):
    path, taps, _ = small
    with pytest.raises(Stopped):
        measure_clip(path, taps, SCENARIO, cancel=lambda: True)
    asked = []

    def later() -> bool:  # stop in the second pass, after the first was read whole
        asked.append(1)
        return len(asked) > 100

    with pytest.raises(Stopped):
        measure_clip(path, taps, SCENARIO, cancel=later)
    assert len(asked) == 101


def test_the_clip_is_named_once(tmp_path, capsys):
    path = tmp_path / "kick.mp4"
    path.write_bytes(b"\x00\x01not a video at all" * 500)
    code = main(["measure", str(path), "--corners", "100,200;100,100;300,100;300,200",
                 "--ball-px", "200,250"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("kick.mp4") == 1, err


def test_a_frame_over_the_trackers_size_is_tracked_shrunk_in_the_clips_own_pixels(
        small, monkeypatch):
    """The tracker shrinks a frame over TRACK_MAX_PX (4K to 1080p); what it finds is
    scaled back to the clip's pixels, so the taps, the camera and the kick agree
    with the full-size tracking of the same clip."""
    path, taps, full = small
    monkeypatch.setattr(track, "TRACK_MAX_PX", int(480 * 270 * 0.75**2))  # 360 x 203
    assert track.tracker_size(480, 270) == (360, 202)
    det = track.detect(path, taps.ball_px)
    assert det.first_frame.shape[:2] == (202, 360)
    assert det.info.width_px == 480 and det.info.height_px == 270
    shrunk = measure_clip(path, taps, SCENARIO)
    assert abs(shrunk.terms.speed_mps - full.terms.speed_mps) < 0.05 * full.terms.speed_mps
    assert abs(shrunk.terms.launch_deg - full.terms.launch_deg) < 1.0
    assert abs(shrunk.terms.azimuth_deg - full.terms.azimuth_deg) < 1.0
    assert shrunk.residual_px < 2.0  # in the clip's pixels, as the full-size fit's
