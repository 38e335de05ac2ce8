"""The coaching loop's inputs: measured kicks (one by hand, or a session CSV
uploaded from the coach's device), calibrating a profile from them, and exports
downloaded to the device that asks. Callbacks change the state and signal the
worker; the exports only read the state."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

import viser

from app.gui import card as rc
from app.gui.panels.controls import ControlPanel
from app.gui.state import AppState
from app.gui.widgets import TypedNumber
from app.gui.worker import Worker
from app.web import viser_internals as vi
from app.web.rate import CLICKS, PICTURES, UPLOAD, RateLimit
from physics.coaching.export import captioned_png, kick_csv, kick_report, session_csv, session_json
from physics.coaching.session import (
    MAX_CSV_BYTES,
    MAX_ROWS,
    MeasuredKick,
    SessionError,
    calibrate,
    check_terms,
    read_csv,
    spin_from_contact,
)
from physics.flight import Flight
from physics.kick import KickError, LaunchTerms
from physics.limits import CONTACT_CM, span
from physics.limits import ENTERED as E

PICTURE_SIZE = (720, 1280)  # height, width
# One session in the app, however it was built (uploads, kicks by hand): every kick
# is flown and drawn for every screen, so the app holds no more than one file's worth.
MAX_SESSION_KICKS = MAX_ROWS


@dataclass
class CoachingControls:
    speed: TypedNumber
    launch: TypedNumber
    azimuth: TypedNumber
    spin: TypedNumber
    tilt: TypedNumber
    use_contact: viser.GuiCheckboxHandle
    contact_left: TypedNumber
    contact_up: TypedNumber
    add: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle
    note: viser.GuiMarkdownHandle
    clear: viser.GuiButtonHandle
    calibrate: viser.GuiButtonHandle
    export_kick: viser.GuiButtonHandle
    export_kick_csv: viser.GuiButtonHandle
    export_session_csv: viser.GuiButtonHandle
    export_session_json: viser.GuiButtonHandle
    export_picture: viser.GuiButtonHandle


class CoachingPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 controls: ControlPanel, notify_client: Callable[[object, str, str], None]):
        self.state = state
        self.worker = worker
        self.controls = controls
        self.notify_client = notify_client
        self.upload_limit = RateLimit(**UPLOAD)
        self.busy_limit = RateLimit(**CLICKS)  # Add, exports: each does some work
        self.picture_limit = RateLimit(**PICTURES)
        self.recorder = None  # app/gui/panels/squad.py's Recorder: saves what is accepted
        gui = server.gui
        with gui.add_folder("Measured kicks", expand_by_default=False):
            speed = TypedNumber(gui, "Ball speed (km/h)", 95.0, *span(E.speed_kmh), decimals=1,
                                too_low="is slower than a free kick",
                                too_high="is faster than any human kick")
            launch = TypedNumber(gui, "Launch (deg)", 15.0, *span(E.launch_deg), decimals=1,
                                 unit="°", too_low="would go into the ground",
                                 too_high="is steeper than any free kick")
            azimuth = TypedNumber(gui, "Aim (deg)", 0.0, *span(E.aim_deg), decimals=1, unit="°",
                                  hint="from the line to the target: to the kicker's left "
                                       "above 0, right below 0",
                                  too_low="is too far right to be a kick at goal",
                                  too_high="is too far left to be a kick at goal")
            spin = TypedNumber(gui, "Spin (rpm)", 500.0, *span(E.spin_rpm), decimals=0,
                               too_low="cannot be negative",
                               too_high="is more spin than any kick")
            tilt = TypedNumber(gui, "Spin axis (deg)", 90.0, *span(E.axis_tilt_deg), decimals=0,
                               unit="°", hint="0 backspin (floats), 90 curls left, -90 curls "
                                              "right, 180 topspin (dips)",
                               too_low="goes round past -180", too_high="goes round past 180")
            use_contact = gui.add_checkbox("Spin from the contact point", False,
                                           hint="when the launch monitor gives no spin")
            contact_left = TypedNumber(gui, "Contact left of centre (cm)", 0.0, *span(CONTACT_CM),
                                       decimals=1, hint="seen from behind the ball; right of "
                                                        "centre below 0",
                                       too_low="is off the ball", too_high="is off the ball")
            contact_up = TypedNumber(gui, "Contact above centre (cm)", 0.0, *span(CONTACT_CM),
                                     decimals=1, too_low="is off the ball",
                                     too_high="is off the ball")
            add = gui.add_button("Add measured kick", icon=viser.Icon.PLUS)
            upload = gui.add_upload_button("Import session (CSV)", icon=viser.Icon.UPLOAD,
                                           mime_type=".csv,text/csv",
                                           hint="one kick per row; columns in docs/players.md")
            with gui.add_folder("From video", expand_by_default=False):
                from app.gui.panels.video import VideoPanel

                self.video = VideoPanel(server, gui, self, worker, notify_client)
            note = gui.add_markdown("No measured kicks yet.")
            clear = gui.add_button("Clear session")
            calibrate_button = gui.add_button("Calibrate player from session",
                                              hint="the session's spread becomes the "
                                                   "player's scatter")
        with gui.add_folder("Export", expand_by_default=False):
            export_kick = gui.add_button("Kick report (JSON)", icon=viser.Icon.DOWNLOAD)
            export_kick_csv = gui.add_button("Kick report (CSV)", icon=viser.Icon.DOWNLOAD)
            export_session_csv = gui.add_button("Session (CSV)", icon=viser.Icon.DOWNLOAD)
            export_session_json = gui.add_button("Session (JSON)", icon=viser.Icon.DOWNLOAD)
            export_picture = gui.add_button("Picture (PNG)", icon=viser.Icon.PHOTO)
        self.c = CoachingControls(speed, launch, azimuth, spin, tilt, use_contact, contact_left,
                                  contact_up, add, upload, note, clear, calibrate_button,
                                  export_kick, export_kick_csv, export_session_csv,
                                  export_session_json, export_picture)
        add.on_click(self.on_add)
        upload.on_upload(self.on_upload)
        clear.on_click(self.on_clear)
        calibrate_button.on_click(self.on_calibrate)
        export_kick.on_click(lambda e: self.send(e.client, "freekick-kick.json",
                                                 self.kick_json))
        export_kick_csv.on_click(lambda e: self.send(e.client, "freekick-kick.csv",
                                                     self.kick_csv))
        export_session_csv.on_click(lambda e: self.send(e.client, "freekick-session.csv",
                                                        self.session_csv))
        export_session_json.on_click(lambda e: self.send(e.client, "freekick-session.json",
                                                         self.session_json))
        export_picture.on_click(self.on_picture)

    # ------------------------------------------------------------------ measured kicks
    def measured_terms(self) -> LaunchTerms:
        c = self.c
        speed = float(c.speed.value) / 3.6
        launch = float(c.launch.value)
        if c.use_contact.value:
            spin, tilt = spin_from_contact(speed, launch, float(c.contact_left.value),
                                           float(c.contact_up.value),
                                           self.state.scenario.ball_radius_m)
        else:
            spin, tilt = float(c.spin.value), float(c.tilt.value)
        terms = LaunchTerms(speed, launch, float(c.azimuth.value), spin, tilt)
        check_terms(terms)
        return terms

    def typed_problem(self) -> str | None:
        """A field whose typed value was refused and is not yet put back: Add would
        add a kick other than the one on the screen."""
        c = self.c
        fields = [c.speed, c.launch, c.azimuth]
        fields += [c.contact_left, c.contact_up] if c.use_contact.value else [c.spin, c.tilt]
        for f in fields:
            if f.problem is not None:
                return f.problem.replace("**", "")
        return None

    def on_add(self, event) -> None:
        if not self.busy_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        problem = self.typed_problem()
        if problem is not None:
            self.notify_client(event.client, "Not added", problem)
            return
        try:
            terms = self.measured_terms()
        except (KickError, TypeError, ValueError) as exc:
            self.notify_client(event.client, "Not a kick", plain_kick_error(str(exc)))
            return
        why = self.add_measured(terms, event.client)
        if why is not None:
            self.notify_client(event.client, "Not added", why)

    def add_measured(self, terms: LaunchTerms, client, label: str | None = None) -> str | None:
        """The one way a kick entered by hand (or measured from a video: its label)
        joins the session, from the coach's panel or the player's: checked against the
        picked player, added, saved, flown. Returns why it was not added, or None."""
        with self.state.lock:
            why = outside_player(terms, self.state.player)
            if why is not None:
                return why
            if len(self.state.measured) >= MAX_SESSION_KICKS:
                return f"The session holds {MAX_SESSION_KICKS:,} kicks; clear it first."
            n = sum(1 for k in self.state.measured if k.line == 0) + 1
            kick = MeasuredKick(0, label or f"entered {n}", terms)
            self.state.measured.append(kick)
        if self.recorder is not None:
            self.recorder.kick_added(kick, client)
        self.worker.signal("session")
        return None

    def on_upload(self, event) -> None:
        uploaded = self.c.upload.value
        # The handle holds the file's bytes until the next upload; nothing needs them
        # once read, and Clear session should leave nothing behind.
        vi.clear_upload(self.c.upload)
        if not self.upload_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many uploads",
                               "This screen sent several files in a short time; wait a moment.")
            return
        self.import_csv(str(uploaded.name)[:200], uploaded.content, event.client)

    def import_csv(self, name: str, content: bytes, client=None) -> None:
        if len(content) > MAX_CSV_BYTES:
            self.notify_client(client, "Cannot import", f"{name} is {len(content):,} bytes; "
                               f"the limit is {MAX_CSV_BYTES:,} (about {MAX_ROWS} kicks)")
            self.say(f"**{rc.escape(name)} not imported**: {len(content):,} bytes is more than a "
                     f"session (at most {MAX_CSV_BYTES:,} bytes, {MAX_ROWS:,} kicks).")
            return
        try:
            text = content.decode("utf-8-sig")
        except UnicodeDecodeError:
            self.notify_client(client, "Cannot import", f"{name} is not text")
            return
        rows = sum(1 for line in text.splitlines()[1:] if line.strip())
        if rows > MAX_ROWS:
            # A session is tens of kicks; a file this long is the wrong file or many
            # sessions: refused whole, at once, before a row is flown or drawn.
            why = (f"{name} has {rows:,} kicks; one session in the app holds at most "
                   f"{MAX_ROWS:,}. Split the file (one session per file) and import it "
                   "in parts.")
            self.notify_client(client, "Cannot import", why)
            self.say(f"**Not imported**: {rc.escape(why)}")  # the name is the screen's
            return
        try:
            session = read_csv(text, self.state.scenario.ball_radius_m)
        except SessionError as exc:
            self.notify_client(client, "Cannot import", f"{name}: {exc}")
            return
        if not session.kicks:
            line, message = session.errors[0]
            with self.state.lock:
                self.state.session_errors = session.errors  # listed under Measured kicks
            self.notify_client(client, "Nothing imported",
                               f"{name}: all {len(session.errors)} rows are bad (line {line}: "
                               f"{message})")
            self.worker.signal("session")
            return
        with self.state.lock:
            held = len(self.state.measured)
            if held + len(session.kicks) > MAX_SESSION_KICKS:
                refused = True
            else:
                refused = False
                self.state.measured.extend(session.kicks)
                self.state.session_errors = session.errors
        if refused:
            self.notify_client(client, "Cannot import",
                               f"{name}: the session would hold {held + len(session.kicks):,} "
                               f"kicks; the limit is {MAX_SESSION_KICKS:,}. Clear session first.")
            return
        if self.recorder is not None:
            self.recorder.session_imported(name, session, client)
        if session.errors:
            lines = ", ".join(str(line) for line, _ in session.errors[:8])
            self.notify_client(client, f"Imported {len(session.kicks)} kicks",
                               f"{len(session.errors)} bad lines skipped ({lines}); "
                               "see Measured kicks")
        self.worker.signal("session")

    def on_clear(self, event) -> None:
        with self.state.lock:
            self.state.measured = []
            self.state.session_errors = []
        if self.recorder is not None:
            self.recorder.cleared()  # the next kick by hand starts a new saved session
        self.worker.signal("session")

    def on_calibrate(self, event) -> None:
        if not self.busy_limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        with self.state.lock:
            base = self.state.player
            kicks = list(self.state.measured)
        if base is None:
            self.notify_client(event.client, "Pick a player first",
                               "Calibration keeps the player's limits and measures the scatter")
            return
        try:
            profile = calibrate(base, kicks)
        except ValueError as exc:
            self.notify_client(event.client, "Cannot calibrate", str(exc))
            return
        if self.recorder is not None:
            self.recorder.calibrated(profile, event.client)
        self.controls.add_player(profile)

    def say(self, text: str) -> None:
        """A line on top of the Measured kicks note (the worker rewrites the note with
        the next session it flies)."""
        self.c.note.content = text

    # ------------------------------------------------------------------ exports
    def kick_json(self) -> bytes | None:
        report = self.kick_report()
        return None if report is None else json.dumps(report, indent=1).encode()

    def kick_csv(self) -> bytes | None:
        report = self.kick_report()
        return None if report is None else kick_csv(report).encode()

    def kick_report(self) -> dict | None:
        with self.state.lock:
            best: Flight | None = self.state.best
            s = self.state.scenario
            r = self.state.robustness
            # No player picked: the chance shown is the default taker's, named as his.
            player = self.state.player or (self.state.default_taker if r is not None
                                           else None)
            objective = self.state.objective
        if best is None:
            return None
        return kick_report(s, best, r, player, objective)

    def session_csv(self) -> bytes | None:
        with self.state.lock:
            flown = list(self.state.flown)
        return session_csv(flown).encode() if flown else None

    def session_json(self) -> bytes | None:
        with self.state.lock:
            flown = list(self.state.flown)
            errors = list(self.state.session_errors)
            s = self.state.scenario
        return json.dumps(session_json(s, flown, errors)).encode() if flown else None

    def send(self, client, filename: str, build: Callable[[], bytes | None]) -> None:
        if client is not None and not self.busy_limit.allow(client.client_id):
            self.notify_client(client, "Too many downloads", "Wait a moment.")
            return
        content = build()
        if content is None:
            what = "a solved kick" if "kick." in filename else "measured kicks"
            self.notify_client(client, "Nothing to export yet", f"There are no {what}.")
            return
        if client is None:
            return
        client.send_file_download(filename, content, save_immediately=True)

    def on_picture(self, event) -> None:
        """The clicking device's own 3D view, rendered by its browser, as a PNG."""
        client = event.client
        if client is None:
            return
        # A render holds one of viser's 32 callback threads for up to 30 s: a screen
        # pressing this in a loop would hold them all.
        if not self.picture_limit.allow(client.client_id):
            self.notify_client(client, "Too many pictures", "Wait for the last one.")
            return
        try:
            image = client.get_render(*PICTURE_SIZE, transport_format="png", timeout=30.0)
        except Exception as exc:  # the browser did not answer: tell, keep going
            self.notify_client(client, "No picture", f"The browser did not render: {exc}")
            return
        client.send_file_download("freekick.png", captioned_png(image, self.caption()),
                                  save_immediately=True)

    def caption(self) -> list[str]:
        """The picture's caption: the situation, the shown kick and P(goal)."""
        with self.state.lock:
            best: Flight | None = self.state.best
            s = self.state.scenario
            r = self.state.robustness
            needle = self.state.needle_robustness
            player = self.state.player or (self.state.default_taker if r is not None
                                           else None)
            objective = self.state.objective
        if best is None:
            return [f"Situation: {rc.situation_words(s)}", "No solved kick yet."]
        return rc.caption_lines(s, best, r, player, needle, objective)


def plain_kick_error(message: str) -> str:
    """physics.coaching.session.check_terms's words with the units a coach reads."""
    return (message.replace("speed_mps", "ball speed").replace("launch_deg", "launch")
            .replace("azimuth_deg", "aim").replace("spin_rpm", "spin"))


def outside_player(terms: LaunchTerms, player) -> str | None:
    """A measured kick the picked player cannot have struck (faster or with more spin
    than his profile allows), in plain words; None when it fits or no one is picked."""
    if player is None:
        return None
    name = player.name[:60]
    kmh = terms.speed_mps * 3.6
    lo, hi = player.min_speed_mps * 3.6, player.max_speed_mps * 3.6
    fix = "pick the player who took it (Ball & scenario > Player), or none"
    if kmh > hi + 0.05:
        return f"{kmh:.0f} km/h is faster than {name} kicks (at most {hi:.0f} km/h): {fix}."
    if kmh < lo - 0.05:
        return f"{kmh:.0f} km/h is slower than {name} kicks (at least {lo:.0f} km/h): {fix}."
    s_lo, s_hi = player.spin_rpm
    if terms.spin_rpm > s_hi + 0.5:
        return (f"{terms.spin_rpm:.0f} rpm is more spin than {name} gives a ball (at most "
                f"{s_hi:.0f} rpm): {fix}.")
    return None
