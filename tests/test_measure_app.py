"""Measured kicks > From video, checked on the server without a browser: the clip's
upload limit (its own, above the CSV's), and bad typed pixels refused in words."""

from __future__ import annotations

import pytest
import viser
from viser import _messages

from app.gui.panels.video import MAX_VIDEO_BYTES
from app.web.guard import MAX_UPLOAD_BYTES


@pytest.fixture(scope="module")
def app():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    built = build_app(server, "default", start=False)
    yield built
    built.stop()
    server.stop()


class Event:
    client = None
    client_id = 4242


def start_upload(app, handle, uuid: str, size: int) -> None:
    message = _messages.FileTransferStartUpload(handle._impl.uuid, uuid, "kick.mp4",
                                                "video/mp4", part_count=10, size_bytes=size)
    for check in app.server._websock_server._incoming_handlers[
            _messages.FileTransferStartUpload][:1]:
        check(Event.client_id, message)
    return message


def test_the_clip_has_its_own_upload_limit_and_the_csv_keeps_its(app):
    video = app.coaching.video.upload
    csv = app.coaching.c.upload
    ok = start_upload(app, video, "v1", 5 * MAX_UPLOAD_BYTES)  # a 5 MB clip: accepted
    assert ok.source_component_uuid == video._impl.uuid
    big = start_upload(app, video, "v2", MAX_VIDEO_BYTES + 1)
    assert big.source_component_uuid == ""  # viser's handler then keeps nothing
    assert f"the limit is {MAX_VIDEO_BYTES:,}" in app.guard.refused[-1][1]
    csv_big = start_upload(app, csv, "c1", 5 * MAX_UPLOAD_BYTES)
    assert csv_big.source_component_uuid == ""
    assert f"the limit is {MAX_UPLOAD_BYTES:,}" in app.guard.refused[-1][1]


def test_a_file_that_is_no_video_is_refused_in_words(app):
    panel = app.coaching.video
    panel.upload._impl.value = viser.UploadedFile("notes.txt", b"hello")
    panel.on_upload(Event())
    assert "not a video" in panel.note.content
    assert panel.clip is None and panel.measure.disabled


@pytest.mark.parametrize("corners, ball, words", [
    ("", "10,10", "Upload a clip first"),
])
def test_measure_before_a_clip_says_so(app, corners, ball, words):
    panel = app.coaching.video
    panel.corners.value, panel.ball.value = corners, ball
    panel.on_measure(Event())
    assert words in panel.note.content


def test_typed_pixels_are_checked_against_the_frame(app, tmp_path):
    panel = app.coaching.video
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"x")
    with panel.lock:
        panel.clip, panel.size_px, panel.clip_name = clip, (640, 360), "clip.mp4"
    try:
        for corners, ball, words in (
                ("1,2;3,4;5,6", "10,10", "needs 4 pixels"),
                ("1,2;3,4;5,6;7,x", "10,10", "must be numbers"),
                ("1,2;3,4;5,6;7,8", "nan,3", "finite"),
                ("1,2;3,4;5,6;700,8", "10,10", "corner 4 (700, 8) lies outside the 640 x 360")):
            panel.corners.value, panel.ball.value = corners, ball
            panel.on_measure(Event())
            assert words in panel.note.content, (corners, ball, panel.note.content)
            assert not panel.measuring
    finally:
        with panel.lock:
            panel.clip, panel.size_px = None, None
