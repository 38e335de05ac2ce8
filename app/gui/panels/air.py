"""The "Air & model" inputs: the aerodynamic model, the ball, the match conditions
(a venue preset, altitude, temperature, humidity), spin decay, the overlay of the
same kick flown with the other model, and calibrating the ball from the session.
Like every GUI callback, these only change the state and signal the worker (the
calibration flies batches on the parallel kernels, so it runs there too)."""

from __future__ import annotations

import html
from collections.abc import Callable
from dataclasses import dataclass

import viser

from app.gui.state import AppState
from app.gui.worker import Worker
from physics import aero
from physics import limits as L
from physics.atmosphere import VENUES, Conditions
from physics.ball import BallType, load_ball, shipped_balls
from physics.limits import span
from physics.scenario import ScenarioError

CUSTOM = "custom"


@dataclass
class AirControls:
    model: viser.GuiDropdownHandle
    ball: viser.GuiDropdownHandle
    calibrate: viser.GuiButtonHandle
    ball_note: viser.GuiMarkdownHandle
    venue: viser.GuiDropdownHandle
    altitude: viser.GuiSliderHandle
    temperature: viser.GuiSliderHandle
    humidity: viser.GuiSliderHandle
    spin_decay: viser.GuiSliderHandle
    compare: viser.GuiCheckboxHandle
    air: viser.GuiMarkdownHandle
    comparison: viser.GuiMarkdownHandle
    syncing: bool = False


class AirPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None]):
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        # The balls a screen may pick, by label: the shipped ones, the scenario's own and
        # any calibrated here. The server's list: a label the browser makes up is refused.
        self.balls: dict[str, BallType] = {name: load_ball(name) for name in shipped_balls()}
        self.balls.setdefault(state.scenario.ball_type.name, state.scenario.ball_type)
        gui = server.gui
        with gui.add_folder("Air & model", expand_by_default=False):
            model = gui.add_dropdown("Aerodynamics", list(aero.MODELS),
                                     initial_value=state.scenario.aero,
                                     hint="measured: wind-tunnel fits for a real ball; "
                                          "paper: Zohdi (2023) section 2")
            ball = gui.add_dropdown("Ball", list(self.balls),
                                    initial_value=state.scenario.ball_type.name,
                                    hint="the make of ball (docs/validation.md); the paper's "
                                         "model has no ball to pick")
            calibrate = gui.add_button(
                "Calibrate ball from session", icon=viser.Icon.TARGET,
                hint="fit the ball's drag and lift to the session's kicks that say where they "
                     "crossed the goal line or landed (docs/validation.md)")
            ball_note = gui.add_markdown("")
            venue = gui.add_dropdown("Venue", [*VENUES, CUSTOM], initial_value=CUSTOM)
            altitude = gui.add_slider("Altitude (m)", *span(L.ALTITUDE), 10.0, 0.0)
            temperature = gui.add_slider("Temperature (degC)", *span(L.TEMPERATURE), 0.5, 15.0)
            humidity = gui.add_slider("Humidity (%)", *span(L.HUMIDITY), 1.0, 50.0)
            spin_decay = gui.add_slider("Spin decay tau (s)", *span(L.SPIN_DECAY), 1.0, 0.0,
                                        hint="0: the spin stays constant, as in the paper")
            compare = gui.add_checkbox("Overlay the other model", False,
                                       hint="fly the shown kick with the other model too")
            air = gui.add_markdown("")
            comparison = gui.add_markdown("")
        self.c = AirControls(model, ball, calibrate, ball_note, venue, altitude, temperature,
                             humidity, spin_decay, compare, air, comparison)
        for h in (model, altitude, temperature, humidity, spin_decay):
            h.on_update(self.on_air)
        ball.on_update(self.on_ball)
        calibrate.on_click(self.on_calibrate)
        worker.ball_listeners.append(self.on_ball_fitted)
        venue.on_update(self.on_venue)
        compare.on_update(self.on_compare)
        self.sync()

    def sync(self) -> None:
        """Set the inputs from the state's scenario without treating it as an edit."""
        c = self.c
        with self.state.lock:
            s = self.state.scenario
            c.syncing = True
            try:
                c.model.value = s.aero
                if s.ball_type.name not in self.balls:
                    self.balls[s.ball_type.name] = s.ball_type
                    c.ball.options = list(self.balls)
                c.ball.value = s.ball_type.name
                cond = s.conditions or Conditions(0.0, 15.0, 0.0)
                c.altitude.value = min(4000.0, max(0.0, cond.altitude_m))
                c.temperature.value = min(40.0, max(-10.0, cond.temperature_k - 273.15))
                c.humidity.value = 100.0 * cond.relative_humidity
                c.spin_decay.value = min(60.0, s.spin_decay_s or 0.0)
                c.venue.value = self.venue_of(cond.altitude_m)
                c.air.content = self.air_text()
            finally:
                c.syncing = False

    @staticmethod
    def venue_of(altitude_m: float) -> str:
        for name, h in VENUES.items():
            if abs(h - altitude_m) < 1.0:
                return name
        return CUSTOM

    def air_text(self) -> str:
        s = self.state.scenario
        lines = [f"Air **{s.air_density_kg_m3:.3f} kg/m^3**, viscosity "
                 f"{s.air_viscosity_pa_s * 1e6:.2f} uPa s."]
        if s.aero == "measured":
            crisis = s.ball_type.crisis_speed_mps(s.air_density_kg_m3, s.air_viscosity_pa_s,
                                                  s.ball_radius_m)
            name = html.escape(s.ball_type.name)
            lines.append(f"Ball **{name}**: drag crisis at about {crisis:.1f} m/s "
                         f"({crisis * 3.6:.0f} km/h).")
        return " ".join(lines)

    # ------------------------------------------------------------------ callbacks
    def on_venue(self, event) -> None:
        c = self.c
        if c.syncing or c.venue.value == CUSTOM:
            return
        altitude = VENUES.get(c.venue.value)  # the server's list, not the browser's
        if altitude is None:
            self.notify_client(event.client, "Not possible",
                               f"no venue named {str(c.venue.value)[:80]!r}")
            return
        c.altitude.value = altitude  # its own callback applies it

    def on_air(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        with self.state.lock:
            s = self.state.scenario
            try:
                new = s.replace(aero=c.model.value,
                                spin_decay_s=c.spin_decay.value or None)
                new = new.with_conditions(Conditions(
                    altitude_m=float(c.altitude.value),
                    temperature_c=float(c.temperature.value),
                    relative_humidity=float(c.humidity.value) / 100.0))
            except (ScenarioError, TypeError, ValueError) as exc:  # a value no check let by
                self.notify_client(event.client, "Not possible", str(exc))
                self.sync()
                return
            if new == s:
                return
            self.state.set_scenario(new)
            venue = self.venue_of(c.altitude.value)
            c.air.content = self.air_text()
        if c.venue.value != venue:
            c.syncing = True
            c.venue.value = venue
            c.syncing = False
        self.worker.resolve_soon()  # the kick for this air
        self.worker.signal("scenario")

    def on_compare(self, event) -> None:
        with self.state.lock:
            self.state.compare_models = self.c.compare.value
        self.worker.signal("compare")

    def on_ball(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        ball = self.balls.get(c.ball.value)  # the server's list, not the browser's
        if ball is None:
            self.notify_client(event.client, "Not possible",
                               f"no ball named {str(c.ball.value)[:80]!r}")
            self.sync()
            return
        with self.state.lock:
            s = self.state.scenario
            if s.ball_type == ball:
                return
            self.state.set_scenario(s.replace(ball_type=ball))
            c.air.content = self.air_text()
        self.worker.resolve_soon()  # the kick for this ball
        self.worker.signal("scenario")

    def on_calibrate(self, event) -> None:
        with self.state.lock:
            seen = sum(1 for k in self.state.measured if k.observed is not None)
        if seen == 0:
            self.notify_client(
                event.client, "Nothing to calibrate from",
                "load a session whose kicks say where they crossed the goal line (cross_y_m, "
                "cross_z_m) or landed (land_x_m, land_y_m): docs/validation.md")
            return
        self.c.ball_note.content = f"Calibrating the ball from {seen} observed kicks..."
        self.worker.calibrate_ball(event.client)

    def on_ball_fitted(self, fit, problem: str | None, client) -> None:
        """The worker's answer: a fitted ball (picked, for every screen), or why not."""
        c = self.c
        if fit is None:
            c.ball_note.content = f"Not calibrated: {html.escape(problem or '')}"
            self.notify_client(client, "Ball not calibrated", problem or "")
            return
        label = fit.ball.name
        self.balls[label] = fit.ball
        c.syncing = True
        try:
            c.ball.options = list(self.balls)
            c.ball.value = label
        finally:
            c.syncing = False
        c.air.content = self.air_text()
        c.ball_note.content = fit_words(fit)


def fit_words(fit) -> str:
    """A calibrated ball in a coach's words: how much more (or less) the air holds it
    back and how much harder it bends than the ball it was fitted from."""

    def more(k: float) -> str:
        return f"{abs(k - 1) * 100:.0f} % {'more' if k >= 1 else 'less'}"

    base = html.escape(str(fit.ball.calibration.get("from_ball", "the ball")))
    return (f"**{html.escape(fit.ball.name)}**: {more(fit.drag)} air resistance and "
            f"{more(fit.lift)} bend than {base} (+/- {fit.drag_sd * 100:.0f} % and "
            f"{fit.lift_sd * 100:.0f} %), fitted on {len(fit.kicks)} kicks, which now fly within "
            f"{fit.rms_position_m * 100:.0f} cm of where they were seen.")
