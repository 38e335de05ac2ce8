"""Measured kicks > From video: a clip uploaded from the tablet, its first frame
shown with a pixel grid, the goal's four corners and the ball tapped on the frame
in the scene (app/gui/frame_taps.py, issue 31) or typed, and the kick measured
(physics/measure, docs/measure.md) on the worker; the measured kick joins the
session beside the optimum, its uncertainty said in a coach's words.

Every value is checked on the server: the clip's size here and in app/web/guard.py
(before it is buffered), its frames, rate and length in physics/measure/track.py,
the typed pixels against the frame. One clip at a time for the app, as one
session: a new upload replaces it."""

from __future__ import annotations

import shutil
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

from app.gui import card as rc
from app.gui.frame_taps import TAP_NAMES, TapBoard
from app.web import viser_internals as vi
from app.web.guard import allow_upload
from app.web.rate import CLICKS, UPLOAD, RateLimit
from physics.measure import MeasureError, taps

# A phone's clip of one kick (a few seconds of 1080p) is 5-30 MB.
MAX_VIDEO_BYTES = 50_000_000
SUFFIXES = (".mp4", ".mov", ".m4v", ".avi", ".mkv", ".webm", ".3gp")
PREVIEW_WIDTH_PX = 640  # the first frame as shown in the panel
GRID_PX = 100  # a labelled line every this many of the clip's own pixels
INTRO = ("Film from behind the ball (or up to about 30 degrees to its side), the whole "
         "goal and the ball in the frame, the clip starting before the kick; then upload it "
         "here.")
# A tap is a coach's finger: a few a second at most, and a flood is not drawn.
TAPS = dict(per_second=4.0, burst=12)


class VideoPanel:
    """The From video folder's controls, built inside Measured kicks."""

    def __init__(self, server: viser.ViserServer, gui, coaching, worker,
                 notify_client: Callable[[object, str, str], None]):
        self.coaching = coaching  # app.gui.panels.coaching.CoachingPanel: add_measured, state
        self.worker = worker
        self.notify_client = notify_client
        self.upload_limit = RateLimit(**UPLOAD)
        self.click_limit = RateLimit(**CLICKS)
        self.lock = threading.Lock()
        self.folder = Path(tempfile.mkdtemp(prefix="freekick-video-"))
        self.clip: Path | None = None  # the clip on the server's disk
        self.clip_name = ""
        self.size_px: tuple[int, int] | None = None  # its frame (width, height)
        self.measuring = False
        self.measured = 0
        self.upload = gui.add_upload_button("Upload clip (video)", icon=viser.Icon.VIDEO,
                                            mime_type="video/*",
                                            hint=f"at most {MAX_VIDEO_BYTES // 1_000_000} MB, "
                                                 "20 s, 24-1000 fps")
        allow_upload(server, self.upload, MAX_VIDEO_BYTES)
        self.note = gui.add_markdown(INTRO)
        self.image = gui.add_image(np.full((36, 64, 3), 40, dtype=np.uint8),
                                   label="First frame", format="jpeg", visible=False)
        self.tap = gui.add_button("Tap the frame", icon=viser.Icon.HAND_FINGER, disabled=True,
                                  hint="the first frame fills the view: tap the goal's four "
                                       "corners, then the ball; pinch to zoom, two fingers "
                                       "to move")
        self.undo = gui.add_button("Undo tap", icon=viser.Icon.ARROW_BACK_UP, disabled=True)
        self.back = gui.add_button("Back to the pitch", icon=viser.Icon.ARROW_BACK,
                                   disabled=True)
        self.corners = gui.add_text("Goal corners (px)", "",
                                    hint="u,v;u,v;u,v;u,v: left post's foot, left post's top, "
                                         "right post's top, right post's foot, as the camera "
                                         "sees them (read them off the grid)")
        self.ball = gui.add_text("Ball at rest (px)", "", hint="u,v: the ball's centre")
        self.measure = gui.add_button("Measure kick", icon=viser.Icon.RULER_MEASURE,
                                      disabled=True)
        self.board = TapBoard(server)
        self.tap_limit = RateLimit(**TAPS)
        self.first_frame: np.ndarray | None = None  # BGR, the clip's own pixels
        self.stop_button = gui.add_button("Stop measuring", icon=viser.Icon.PLAYER_STOP,
                                          disabled=True, hint="end the clip's reading or "
                                          "measuring now (a solve waiting starts)")
        self.upload.on_upload(self.on_upload)
        self.measure.on_click(self.on_measure)
        self.stop_button.on_click(self.on_stop)
        self.tap.on_click(self.on_tap_mode)
        self.undo.on_click(self.on_undo)
        self.back.on_click(self.on_back)
        self.board.image.on_click(self.on_tap)

    def stop(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    # -- callbacks (a thread of viser's pool): checks, then the worker
    def on_stop(self, event) -> None:
        """End the video job now: it reads the worker's flag between frames and
        between the fit's stages, and says it stopped."""
        if not self.click_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        self.worker.video_cancel.set()

    def on_upload(self, event) -> None:
        uploaded = self.upload.value
        vi.clear_upload(self.upload)  # the bytes are ours now
        if not self.upload_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many uploads", "Wait a moment.")
            return
        name = Path(str(uploaded.name)[:200]).name or "clip"
        content = uploaded.content
        suffix = Path(name).suffix.lower()
        why = None
        if len(content) > MAX_VIDEO_BYTES:
            why = f"{name} is {len(content):,} bytes; the limit is {MAX_VIDEO_BYTES:,}"
        elif not content:
            why = f"{name} is empty"
        elif suffix not in SUFFIXES:
            why = f"{name} is not a video ({', '.join(SUFFIXES)})"
        if why is not None:
            self.notify_client(event.client, "Cannot use the clip", why)
            self.note.content = f"**Not used**: {rc.escape(why)}"
            return
        with self.lock:
            if self.measuring:
                self.notify_client(event.client, "Measuring", "Wait for the kick being "
                                   "measured first.")
                return
            for old in self.folder.iterdir():
                old.unlink(missing_ok=True)
            path = self.folder / f"clip{suffix}"
            path.write_bytes(content)
            self.clip, self.clip_name, self.size_px = None, name, None
        self.measure.disabled = True
        self.note.content = f"Reading {rc.escape(name)} ..."
        self.worker.run_video(lambda: self.read_first_frame(path, name, event.client))
        self.stop_button.disabled = False

    def on_measure(self, event) -> None:
        client = event.client
        if not self.click_limit.allow(event.client_id):
            self.notify_client(client, "Too many clicks", "Wait a moment.")
            return
        with self.lock:
            clip, size = self.clip, self.size_px
            if clip is None or size is None:
                why = "Upload a clip first."
            elif self.measuring:
                why = "A kick is being measured; wait for it."
            else:
                why = None
        if why is None:
            try:
                corners = taps.parse_corners(self.corners.value, "the goal corners")
                ball = taps.parse_pixel(self.ball.value, "the ball")
            except MeasureError as exc:
                why = str(exc)
            else:
                w, h = size
                for what, (u, v) in (*((f"corner {i + 1}", c) for i, c in enumerate(corners)),
                                     ("the ball", ball)):
                    if not (0 <= u <= w and 0 <= v <= h):
                        why = f"{what} ({u:g}, {v:g}) lies outside the {w} x {h} px frame"
                        break
                if why is None:
                    why = goal_problem(corners, ball)  # before the worker decodes a frame
        if why is not None:
            self.notify_client(client, "Cannot measure", why)
            self.note.content = f"**Not measured**: {rc.escape(why)}"
            return
        with self.lock:
            self.measuring = True
        self.measure.disabled = True
        self.note.content = f"Measuring the kick in {rc.escape(self.clip_name)} ..."
        self.worker.run_video(lambda: self.fit(clip, corners, ball, client))
        self.stop_button.disabled = False

    def on_tap_mode(self, event) -> None:
        """This screen looks straight at the first frame in the scene, to tap on it."""
        if not self.click_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        with self.lock:
            ready = self.clip is not None
        if not ready:
            self.notify_client(event.client, "Cannot tap", "Upload a clip first.")
            return
        self.board.look(event.client)
        self.undo.disabled = False
        self.back.disabled = False
        self.say_taps(self.board.snapshot())

    def on_back(self, event) -> None:
        if not self.click_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        self.board.back(event.client)

    def on_undo(self, event) -> None:
        if not self.click_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        self.board.undo()
        self.taps_changed()

    def on_tap(self, event) -> None:
        """A tap on the board: checked (the ray, the frame) and marked, or refused in
        one line."""
        if not self.tap_limit.allow(getattr(event, "client_id", None)):
            return
        with self.lock:
            busy = self.measuring
        if busy:
            self.notify_client(event.client, "Measuring", "Wait for the kick being measured.")
            return
        got = self.board.add(getattr(event, "ray_origin", None),
                             getattr(event, "ray_direction", None))
        if isinstance(got, str):
            self.notify_client(event.client, "Tap not taken", got[0].upper() + got[1:] + ".")
            self.note.content = f"**Tap not taken**: {rc.escape(got)}."
            return
        self.taps_changed()

    def taps_changed(self) -> None:
        """The typed fields and the panel's still follow the taps."""
        import cv2

        from app.gui.frame_taps import marked

        taps = self.board.snapshot()
        self.corners.value = (";".join(f"{u:.1f},{v:.1f}" for u, v in taps[:4])
                              if len(taps) >= 4 else "")
        self.ball.value = f"{taps[4][0]:.1f},{taps[4][1]:.1f}" if len(taps) >= 5 else ""
        with self.lock:
            first = self.first_frame
        if first is not None:
            self.image.image = cv2.cvtColor(preview(marked(first, taps, 1.0)),
                                            cv2.COLOR_BGR2RGB)
        self.say_taps(taps)

    def say_taps(self, taps) -> None:
        n = len(taps)
        done = "; ".join(f"{i + 1}: {u:.0f}, {v:.0f} px" for i, (u, v) in enumerate(taps))
        if n < len(TAP_NAMES):
            what = (f"Tap {n + 1} of {len(TAP_NAMES)}: **{TAP_NAMES[n]}**"
                    + (" (where the inside of the post meets the grass or the bar)"
                       if n < 4 else "") + ". Pinch to zoom in, two fingers to move.")
        else:
            what = "All five tapped: press **Measure kick** (or Undo tap to redo the last)."
        self.note.content = what + (f" Tapped {done}." if done else "")

    # -- on the worker
    def read_first_frame(self, path: Path, name: str, client) -> None:
        """The clip's header and first frame only (physics/measure/track.py's probe):
        the bounds, the pixel budget included, are checked before any other frame is
        decoded; the whole clip is read when the kick is measured."""
        import cv2

        from physics.measure import MeasureError
        from physics.measure.track import probe

        try:
            info, first = probe(path, name)
        except MeasureError as exc:
            self.note.content = f"**{rc.escape(name)} cannot be used**: {rc.escape(str(exc))}"
            self.notify_client(client, "Cannot use the clip", str(exc))
            return
        finally:
            self.stop_button.disabled = True
        with self.lock:
            self.clip, self.size_px = path, (info.width_px, info.height_px)
            self.first_frame = first
        self.board.show_frame(first)
        self.corners.value, self.ball.value = "", ""
        self.image.image = cv2.cvtColor(preview(first), cv2.COLOR_BGR2RGB)
        self.image.visible = True
        self.measure.disabled = False
        self.tap.disabled = False
        frames = f", {info.declared_frames} frames" if info.declared_frames else ""
        self.note.content = (
            f"**{rc.escape(name)}**: {info.width_px} x {info.height_px} px, {info.fps:g} fps"
            f"{frames}. Press **Tap the frame** and tap the goal's four corners and the "
            f"ball on it (or type them in the clip's pixels: the grid's lines are every "
            f"{GRID_PX} px), then Measure kick.")

    def fit(self, clip: Path, corners, ball, client) -> None:
        from physics.measure import MeasureError, Stopped
        from physics.measure.camera import Taps
        from physics.measure.fit import measure_clip

        scenario = self.coaching.state.scenario
        try:
            try:
                # Named as the coach uploaded it, not as the server keeps it (clip.mp4).
                m = measure_clip(clip, Taps(corners, ball), scenario,
                                 cancel=self.worker.video_cancel.is_set, name=self.clip_name)
            except Stopped:
                self.note.content = (f"**Stopped**: the kick in {rc.escape(self.clip_name)} "
                                     "was not measured.")
                return
            except MeasureError as exc:
                self.note.content = f"**Not measured**: {rc.escape(str(exc))}"
                self.notify_client(client, "Cannot measure", str(exc))
                return
            self.measured += 1
            label = f"video {self.measured}"
            why = self.coaching.add_measured(m.terms, client, label=label)
            if why is not None:
                self.note.content = f"**Measured but not added**: {rc.escape(why)}"
                self.notify_client(client, "Not added", why)
                return
            notes = "".join(f" Note: {rc.escape(n)}." for n in (*m.notes, *m.limits))
            self.note.content = (f"**{label}** ({rc.escape(self.clip_name)}, {m.frames_used} "
                                 f"frames, {m.residual_px:.1f} px): {rc.escape(m.words())}."
                                 + notes)
        finally:
            with self.lock:
                self.measuring = False
            self.measure.disabled = self.clip is None
            self.stop_button.disabled = True


def goal_problem(corners, ball) -> str | None:
    """Why four corners and a ball cannot be a goal seen from the front, or None
    (physics/measure/camera.py's checks, run on the callback: they cost nothing)."""
    from physics.measure.camera import Taps

    try:
        given = Taps(tuple(corners), tuple(ball))
        given.check_goal_shape()
        given.check_seen_from_front()
    except MeasureError as exc:
        return str(exc)
    return None


def preview(frame: np.ndarray) -> np.ndarray:
    """The first frame, at most PREVIEW_WIDTH_PX wide, with a labelled grid in the
    clip's own pixels so that the corners can be read off it."""
    import cv2

    h, w = frame.shape[:2]
    scale = min(1.0, PREVIEW_WIDTH_PX / w)
    img = cv2.resize(frame, (max(1, round(w * scale)), max(1, round(h * scale))),
                     interpolation=cv2.INTER_AREA) if scale < 1.0 else frame.copy()
    for x in range(0, w, GRID_PX):
        X = round(x * scale)
        cv2.line(img, (X, 0), (X, img.shape[0] - 1), (255, 255, 0), 1)
        cv2.putText(img, str(x), (X + 2, 12), cv2.FONT_HERSHEY_PLAIN, 0.8, (255, 255, 0), 1)
    for y in range(0, h, GRID_PX):
        Y = round(y * scale)
        cv2.line(img, (0, Y), (img.shape[1] - 1, Y), (255, 255, 0), 1)
        cv2.putText(img, str(y), (2, Y + 12), cv2.FONT_HERSHEY_PLAIN, 0.8, (255, 255, 0), 1)
    return img
