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
                ("1,2;3,4;5,6;7,8", "1e999,3", "finite"),
                ("1,2;3,4;5,6;7,8", "nan,3", "must be numbers"),
                ("1,2;3,4;5,6;700,8", "10,10", "corner 4 (700, 8) lies outside the 640 x 360")):
            panel.corners.value, panel.ball.value = corners, ball
            panel.on_measure(Event())
            assert words in panel.note.content, (corners, ball, panel.note.content)
            assert not panel.measuring
    finally:
        with panel.lock:
            panel.clip, panel.size_px = None, None


# --------------------------------------------------------------------------- issue 30


def small_clip(folder):
    import numpy as np

    from physics.kick import LaunchTerms, from_launch_terms
    from physics.measure.camera import Taps, goal_corners_m
    from physics.measure.render import ClipSpec, render_clip, tripod_camera
    from physics.scenario import load

    scenario = load("default")
    kick = from_launch_terms(LaunchTerms(27.0, 14.0, 0.0, 500.0, 60.0),
                             scenario.ball_position_m, scenario.target_m)
    camera = tripod_camera(scenario, 0.0, 480, 270, 60.0)
    path = folder / "clip.avi"  # the name the server keeps an upload under
    render_clip(scenario, kick, camera, ClipSpec(fps=60.0, strike_s=0.15, duration_s=1.3,
                                                 codec="MJPG"), path)
    world = np.vstack([goal_corners_m(scenario.goal_width_m, scenario.goal_height_m),
                       np.array(scenario.ball_position_m)[None, :]])
    uv, _ = camera.project(world)
    return path, Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4]))


def text_of(taps):
    return (";".join(f"{u:.2f},{v:.2f}" for u, v in taps.corners_px),
            f"{taps.ball_px[0]:.2f},{taps.ball_px[1]:.2f}")


def test_corners_that_make_no_goal_never_reach_the_worker(app, tmp_path):
    panel = app.coaching.video
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"x")
    with panel.lock:
        panel.clip, panel.size_px, panel.clip_name = clip, (640, 360), "kick.mp4"
    try:
        for corners, ball, words in (
                ("100,200;200,200;300,200;400,200", "250,250", "do not make a goal"),
                ("100,200;100,100;300,100;300,200", "200,50", "above the crossbar")):
            panel.corners.value, panel.ball.value = corners, ball
            panel.on_measure(Event())
            assert words in panel.note.content, panel.note.content
            assert app.worker._video_job is None and not panel.measuring
    finally:
        with panel.lock:
            panel.clip, panel.size_px = None, None


def test_a_clip_is_named_as_uploaded_not_as_the_server_keeps_it(app, tmp_path):
    panel = app.coaching.video
    path = tmp_path / "clip.mp4"
    path.write_bytes(b"\x00not a video" * 300)
    panel.read_first_frame(path, "Sam's kick.mp4", None)
    assert "Sam&#x27;s kick.mp4" in panel.note.content or "Sam's kick.mp4" in panel.note.content
    assert "clip.mp4" not in panel.note.content


def test_stop_ends_a_video_job_and_a_solve_meanwhile_is_told_it_waits(app, tmp_path,
                                                                     monkeypatch):
    import threading

    from physics.measure import track

    panel = app.coaching.video
    path, taps = small_clip(tmp_path)
    panel.read_first_frame(path, "kick.avi", None)
    assert panel.clip == path and not panel.measure.disabled
    panel.corners.value, panel.ball.value = text_of(taps)
    in_job, pressed = threading.Event(), threading.Event()
    real_detect = track.detect

    def held_detect(*args, **kwargs):  # the job waits here until Stop was pressed
        in_job.set()
        assert pressed.wait(30)
        return real_detect(*args, **kwargs)

    import physics.measure.fit as fit_module

    monkeypatch.setattr(fit_module, "detect", held_detect)
    said: list[tuple[str, str]] = []
    monkeypatch.setattr(app.worker, "notify", lambda title, body: said.append((title, body)))
    panel.on_measure(Event())
    assert panel.measuring and not panel.stop_button.disabled
    job = threading.Thread(target=app.worker.do_video)
    job.start()
    try:
        assert in_job.wait(60)
        assert app.worker.request_solve()  # queued behind the clip: said so
        assert said and said[-1][0] == "The solve waits", said
        panel.on_stop(Event())
    finally:
        pressed.set()
        job.join(120)
        with app.state.lock:
            app.state.solving = False
    assert not job.is_alive()
    assert "**Stopped**" in panel.note.content, panel.note.content
    assert not panel.measuring and panel.stop_button.disabled
    assert not app.worker.video_running.is_set()
    assert len(app.state.measured) == 0  # nothing joined the session
