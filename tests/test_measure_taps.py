"""Taps on the frame (app/gui/frame_taps.py, issue 31), checked on the server without a
browser: a ray meets the board at the pixel it was aimed at; a tap off the frame, a
ray that is not one, a sixth tap are refused in one line; undo; drawings that arrive
out of order never replace a newer one; the panel's fields follow the taps."""

from __future__ import annotations

import concurrent.futures
import math

import numpy as np
import pytest
import viser
from hypothesis import given, settings
from hypothesis import strategies as st

from app.gui.frame_taps import (
    BOARD_CENTRE_M,
    BOARD_ROTATION,
    BOARD_WIDTH_M,
    Frame,
    board_pose,
    pixel_of_ray,
)

FRAME = Frame(1280, 720)


def ray_to(u: float, v: float, eye=None):
    """A ray from a camera in front of the board to the clip's pixel (u, v)."""
    h_m = FRAME.board_height_m
    local = np.array([(u / FRAME.width_px - 0.5) * BOARD_WIDTH_M,
                      (0.5 - v / FRAME.height_px) * h_m, 0.0])
    target = BOARD_CENTRE_M + BOARD_ROTATION @ local
    eye = board_pose(FRAME, 1.0, 0.75)[0] if eye is None else np.asarray(eye, float)
    return eye, (target - eye) / np.linalg.norm(target - eye)


@given(st.floats(0.0, 1280.0), st.floats(0.0, 720.0),
       st.tuples(*[st.floats(-8.0, 8.0)] * 3))
@settings(max_examples=60, deadline=None)
def test_a_ray_meets_the_board_at_the_pixel_aimed_at(u, v, shift):
    # From anywhere in front of the board (a screen zoomed in, panned, turned).
    eye = board_pose(FRAME, 1.0, 0.75)[0] + np.array(shift)
    origin, direction = ray_to(u, v, eye)
    got = pixel_of_ray(FRAME, origin, direction)
    assert not isinstance(got, str)
    assert math.hypot(got[0] - u, got[1] - v) < 1e-6


@pytest.mark.parametrize("origin, direction, words", [
    ((580.0, 0.0, 12.0), (float("nan"), 0.0, 0.0), "not a direction"),
    ((580.0, float("inf"), 12.0), (1.0, 0.0, 0.0), "not a direction"),
    ((580.0, 0.0, 12.0), (0.0, 0.0, 0.0), "not a direction"),
    ((580.0, 0.0, 12.0), (-1.0, 0.0, 0.0), "did not reach"),  # away from the board
    ((620.0, 0.0, 12.0), (-1.0, 0.0, 0.0), "did not reach"),  # from behind it
    ((580.0, 0.0, 12.0), (1.0, 0.9, 0.0), "off the frame"),
    ((580.0, 0.0, 12.0), (1.0, 0.0, -0.9), "off the frame"),
    ("abc", (1.0, 0.0, 0.0), "not three numbers"),
    ((1.0, 2.0), (1.0, 0.0, 0.0), "not three numbers"),
    (None, None, "not three numbers"),
])
def test_a_ray_that_is_no_tap_on_the_frame_is_refused_in_words(origin, direction, words):
    got = pixel_of_ray(FRAME, origin, direction)
    assert isinstance(got, str) and words in got and "\n" not in got


@pytest.fixture(scope="module")
def panel():
    import cv2

    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default", start=False)
    video = app.coaching.video
    first = np.full((720, 1280, 3), 90, dtype=np.uint8)
    cv2.circle(first, (640, 600), 12, (240, 240, 240), -1)
    with video.lock:
        video.clip, video.size_px, video.first_frame = video.folder / "clip.mp4", (1280, 720), \
            first
    video.board.show_frame(first)
    yield video
    app.stop()
    server.stop()


class Tap:
    client = None
    client_id = 7

    def __init__(self, origin, direction):
        self.ray_origin, self.ray_direction = origin, direction


AIMED = [(500.0, 400.0), (502.0, 250.0), (780.0, 250.0), (778.0, 401.0), (640.0, 600.0)]


def test_five_taps_fill_the_fields_a_sixth_is_refused_and_undo_takes_one_back(panel):
    panel.board.undo()
    while panel.board.snapshot():
        panel.board.undo()
    for u, v in AIMED:
        panel.on_tap(Tap(*ray_to(u, v)))
    taps = panel.board.snapshot()
    assert np.allclose(taps, AIMED, atol=1e-6)
    assert panel.corners.value == "500.0,400.0;502.0,250.0;780.0,250.0;778.0,401.0"
    assert panel.ball.value == "640.0,600.0"
    assert "All five tapped" in panel.note.content
    panel.on_tap(Tap(*ray_to(10.0, 10.0)))
    assert "**Tap not taken**: all five points are tapped" in panel.note.content
    assert len(panel.board.snapshot()) == 5
    panel.on_undo(Tap(None, None))
    assert len(panel.board.snapshot()) == 4 and panel.ball.value == ""
    assert "Tap 5 of 5: **the ball's centre, at rest**" in panel.note.content
    panel.on_undo(Tap(None, None))
    assert panel.corners.value == ""  # three corners are no goal yet


def test_a_tap_off_the_frame_or_not_a_ray_is_refused_and_marks_nothing(panel):
    before = panel.board.snapshot()
    for origin, direction in [((580.0, 0.0, 12.0), (1.0, 0.9, 0.0)),
                              ((580.0, 0.0, 12.0), (float("nan"), 1.0, 0.0)),
                              (("x", 0, 0), (1.0, 0.0, 0.0))]:
        panel.on_tap(Tap(origin, direction))
        assert panel.note.content.startswith("**Tap not taken**")
        assert panel.board.snapshot() == before


def test_taps_from_many_threads_at_once_all_land_and_the_newest_drawing_stays(panel):
    while panel.board.snapshot():
        panel.board.undo()
    # viser's thread pool runs callbacks out of order: the board's state is the lock's.
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        list(pool.map(lambda uv: panel.board.add(*ray_to(*uv)), AIMED))
    assert np.allclose(sorted(panel.board.snapshot()), sorted(AIMED), atol=1e-6)
    version = panel.board.version
    assert panel.board.drawn == version
    # A drawing of an older snapshot, arriving late, leaves the newer one shown.
    shown = panel.board.image.image.copy()
    panel.board._draw(version - 3)
    assert panel.board.drawn == version
    assert np.array_equal(panel.board.image.image, shown)


def test_the_board_is_drawn_upright_with_every_tap_marked(panel):
    while panel.board.snapshot():
        panel.board.undo()
    blank = panel.board.image.image.copy()
    panel.board.add(*ray_to(1150.0, 600.0))
    marked = panel.board.image.image
    # Sent bottom row first (viser draws an image node's first row at its local -y):
    # the mark at row 600 of the clip's 720 is near the top of the array (columns
    # clear of the caption, which says what to tap next).
    band = slice(1120, 1180)
    changed = np.nonzero(np.any(marked[:, band] != blank[:, band], axis=(1, 2)))[0]
    assert changed.size and abs(float(np.median(changed)) - (720 - 600)) < 30
