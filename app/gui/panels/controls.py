"""The GUI inputs. Every callback only changes the state and signals the worker;
callbacks run in viser's thread pool, so they may overlap and come out of order,
and the state's lock keeps each change whole."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser

from app.gui import card as rc
from app.gui import framing
from app.gui.framing import PRESETS
from app.gui.state import RANGES, AppState
from app.gui.view import add_plot
from app.gui.widgets import TypedNumber, add_inline_note
from app.gui.worker import Worker
from app.web import viser_internals as vi
from physics import limits
from physics import limits as L
from physics.kick import LaunchTerms
from physics.limits import MAX_GENERATIONS, span
from physics.limits import WHAT_IF as W
from physics.player import PlayerProfile, load_player, shipped_players
from physics.scenario import SCENARIOS_DIR, Scenario, ScenarioError, load, shipped_names
from physics.schema import finite
from physics.solvers import METHODS

NO_PLAYER = "none (the scenario's ranges)"
MAX_SEED = limits.MAX_SEED
OBJECTIVES = {"needle: hit the target": "needle", "forgiving: most likely to score": "forgiving"}

SLOW_MOTION = {"real time": 1.0, "1/2 speed": 0.5, "1/4 speed": 0.25, "1/10 speed": 0.1}


def scenario_choices(extra_dir: Path | None) -> dict[str, str]:
    """Shipped scenarios by name, plus any JSON file in the extra folder."""
    choices = {name: name for name in shipped_names()}
    if extra_dir is not None and extra_dir.is_dir() and extra_dir.resolve() != SCENARIOS_DIR:
        for path in sorted(extra_dir.glob("*.json")):
            choices[f"{path.stem} ({extra_dir.name}/)"] = str(path)
    return choices


@dataclass(kw_only=True)
class Controls:
    target_y: viser.GuiSliderHandle
    target_z: viser.GuiSliderHandle
    wall_on: viser.GuiCheckboxHandle
    wall_distance: viser.GuiSliderHandle
    wall_offset: viser.GuiSliderHandle
    wall_width: viser.GuiSliderHandle
    wall_height: viser.GuiSliderHandle
    wall_yaw: viser.GuiSliderHandle
    ball_x: viser.GuiSliderHandle
    ball_y: viser.GuiSliderHandle
    scenario: viser.GuiDropdownHandle
    player: viser.GuiDropdownHandle
    method: viser.GuiDropdownHandle
    objective: viser.GuiDropdownHandle
    generations: TypedNumber
    seed: TypedNumber
    ranges: viser.GuiDropdownHandle
    whatif_on: viser.GuiCheckboxHandle
    speed: viser.GuiSliderHandle
    launch: viser.GuiSliderHandle
    azimuth: viser.GuiSliderHandle
    spin: viser.GuiSliderHandle
    tilt: viser.GuiSliderHandle
    play: viser.GuiButtonHandle
    slow: viser.GuiDropdownHandle
    resolve: viser.GuiCheckboxHandle  # solve on release
    # The places the view writes (handed to it once, by app/gui/main.py's View.connect):
    where: viser.GuiMarkdownHandle  # Target & wall's signed sliders, in words
    whatif_note: viser.GuiMarkdownHandle  # the what-if kick in words
    details: viser.GuiMarkdownHandle  # Advanced: the numbers
    plot: viser.GuiUplotHandle  # Advanced: the convergence plot
    syncing: bool = False


class ControlPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None],
                 scenarios_dir: Path | None, set_camera: Callable[[str, object], None]):
        self.server = server
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        self.choices = scenario_choices(scenarios_dir)
        self.set_camera = set_camera
        self.listeners: list[Callable[[], None]] = []  # other panels to sync on a new scenario
        self.players: dict[str, PlayerProfile] = {n: load_player(n) for n in shipped_players()}
        self.c = self._build()
        self.sync_from_scenario()

    # ------------------------------------------------------------------ building
    def _build(self) -> Controls:
        gui = self.server.gui
        s = self.state.scenario
        half_w = s.goal_width_m / 2
        self.notes = {}

        def noted(handle):  # a note below the control for a refused typed value
            self.notes[vi.uuid_of(handle)] = add_inline_note(self.server, gui, handle)
            return handle

        with gui.add_folder("Target & wall"):
            where = gui.add_markdown(rc.aim_point_words(s))  # kept in words on every change
            target_y = noted(gui.add_slider(
                "Target across (m)", -half_w, half_w, 0.01, s.target_m[1],
                hint="across the goal mouth, from the middle: to the kicker's left below 0, "
                     "right above 0"))
            target_z = noted(gui.add_slider("Target height (m)", 0.0, s.goal_height_m, 0.01,
                                            s.target_m[2]))
            wall_on = gui.add_checkbox("Wall", s.wall is not None)
            wall_distance = noted(gui.add_slider("Wall distance (m)", *span(L.WALL_DISTANCE), 0.05,
                                                   L.WALL_DISTANCE_DEFAULT_M))
            wall_offset = noted(gui.add_slider(
                "Wall offset (m)", *span(L.WALL_OFFSET), 0.05, 0.0,
                hint="sideways along the wall: to the kicker's left below 0, right above 0"))
            wall_width = noted(gui.add_slider("Wall width (m)", *span(L.WALL_WIDTH), 0.05, 2.2))
            wall_height = noted(gui.add_slider("Wall height (m)", *span(L.WALL_HEIGHT), 0.01, 1.85))
            wall_yaw = noted(gui.add_slider("Wall yaw (deg)", *span(L.WALL_YAW), 1.0, 0.0,
                                            hint="0 faces the ball"))
            resolve = gui.add_checkbox("Solve on release", True,
                                       hint="moving the target, wall or ball solves the new "
                                            "situation when you let go")
        with gui.add_folder("Ball & scenario", expand_by_default=False):
            ball_x = noted(gui.add_slider("Ball x (m)", *span(L.BALL_X), 0.1, s.ball_position_m[0],
                                          hint="distance out from the goal line"))
            ball_y = noted(gui.add_slider(
                "Ball y (m)", *span(L.BALL_Y), 0.1, s.ball_position_m[1],
                hint="across the pitch: the kicker's left of the goal below 0, right above 0"))
            names = list(self.choices)
            scenario = gui.add_dropdown("Scenario", names, initial_value=(
                self.state.scenario_name if self.state.scenario_name in names else names[0]))
            player = gui.add_dropdown("Player", [NO_PLAYER, *self.players],
                                      initial_value=NO_PLAYER,
                                      hint="the player's limits become the search ranges, "
                                           "and the result shows the chance of scoring")
            objective = gui.add_dropdown("Objective", list(OBJECTIVES),
                                         initial_value="needle: hit the target",
                                         hint="forgiving needs a player: the kick that scores "
                                              "most often for them")
        with gui.add_folder("What-if kick", expand_by_default=False):
            whatif_on = gui.add_checkbox("Fly my kick", False,
                                         hint="starts from the solved kick; change it and see")
            whatif_note = gui.add_markdown("")
            speed = noted(gui.add_slider("Speed (km/h)", *span(W.speed_kmh), 0.5, 97.0))
            launch = noted(gui.add_slider("Launch (deg)", *span(W.launch_deg), 0.1, 14.0))
            azimuth = noted(gui.add_slider(
                "Aim (deg)", *span(W.aim_deg), 0.1, 2.0,
                hint="from the line to the target: to the kicker's left above 0, right "
                     "below 0"))
            spin = noted(gui.add_slider("Spin (rpm)", *span(W.spin_rpm), 10.0, 550.0))
            tilt = noted(gui.add_slider(
                "Spin axis (deg)", *span(W.axis_tilt_deg), 1.0, 90.0,
                hint="0 backspin (floats), 90 curls left, -90 curls right, 180 topspin "
                     "(dips)"))
        with gui.add_folder("Advanced", expand_by_default=False):
            method = gui.add_dropdown("Method", list(METHODS), initial_value=self.state.method)
            generations = TypedNumber(gui, "Generations", self.state.generations, 1,
                                      MAX_GENERATIONS, whole=True, unit="")
            seed = TypedNumber(gui, "Seed", self.state.seed, 0, MAX_SEED, whole=True, unit="")
            ranges = gui.add_dropdown("Search ranges", list(RANGES), initial_value="scenario")
            details = gui.add_markdown("")
            plot = add_plot(self.server)
        with gui.add_folder("Replay & camera", expand_by_default=False):
            play = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
            slow = gui.add_dropdown("Speed", list(SLOW_MOTION), initial_value="real time")
            for preset in PRESETS:  # app/gui/framing.py frames each for the screen
                gui.add_button(preset).on_click(
                    lambda event, preset=preset: self.set_camera(preset, event.client))
        with gui.add_folder("Demo", expand_by_default=False):
            demo_button = gui.add_button("Demo", icon=viser.Icon.PLAYER_PLAY,
                                         hint="for an audience: famous free kicks rebuilt in "
                                              "the model, then live solves, each replayed")
            demo_note = gui.add_markdown("")
        c = Controls(
            target_y=target_y, target_z=target_z, wall_on=wall_on, wall_distance=wall_distance,
            wall_offset=wall_offset, wall_width=wall_width, wall_height=wall_height,
            wall_yaw=wall_yaw, ball_x=ball_x, ball_y=ball_y, scenario=scenario, player=player,
            method=method, objective=objective, generations=generations, seed=seed,
            ranges=ranges, whatif_on=whatif_on, speed=speed, launch=launch, azimuth=azimuth,
            spin=spin, tilt=tilt, play=play, slow=slow, resolve=resolve, where=where,
            whatif_note=whatif_note, details=details, plot=plot)
        resolve.on_update(self.on_resolve)
        self.demo_button, self.demo_note = demo_button, demo_note
        demo_button.on_click(self.on_demo)
        from app.gui.demo import Demo

        self.demo = Demo(self.worker.show_demo, self.worker.demo_shown, self.set_camera,
                         self.state)
        for h in (target_y, target_z, wall_on, wall_distance, wall_offset, wall_width,
                  wall_height, wall_yaw, ball_x, ball_y):
            h.on_update(self.on_situation)
        scenario.on_update(self.on_pick_scenario)
        player.on_update(self.on_pick_player)
        for h in (method, objective, generations, seed, ranges):
            h.on_update(self.on_solver_settings)
        for h in (whatif_on, speed, launch, azimuth, spin, tilt):
            h.on_update(self.on_whatif)
        play.on_click(self.on_play)
        slow.on_update(self.on_slow)
        return c

    # ------------------------------------------------------------------ syncing
    def sync_from_scenario(self) -> None:
        """Set the inputs from the state's scenario without treating it as an edit."""
        c = self.c
        with self.state.lock:
            s = self.state.scenario
            layout = self.state.wall_layout
            c.syncing = True
            try:
                half_w = s.goal_width_m / 2
                c.target_y.min, c.target_y.max = -half_w, half_w
                c.target_z.max = s.goal_height_m
                c.target_y.value = s.target_m[1]
                c.target_z.value = s.target_m[2]
                c.wall_on.value = layout.enabled
                # Rounded to the slider's step: the box shows the value in use (9.15,
                # not 9.14 from 9.1499999 cut to two decimals).
                for handle, value in ((c.wall_distance, layout.distance_m),
                                      (c.wall_offset, layout.offset_m),
                                      (c.wall_width, layout.width_m),
                                      (c.wall_height, layout.height_m),
                                      (c.wall_yaw, layout.yaw_offset_deg),
                                      (c.ball_x, s.ball_position_m[0]),
                                      (c.ball_y, s.ball_position_m[1])):
                    handle.value = on_slider(handle, value)
                c.generations.value = self.state.generations
            finally:
                c.syncing = False

    # ------------------------------------------------------------------ callbacks
    def on_situation(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        with self.state.lock:
            s = self.state.scenario
            layout = self.state.wall_layout
            saved = dataclasses.asdict(layout)  # put back if the new situation is refused
            layout.enabled = c.wall_on.value
            layout.distance_m = c.wall_distance.value
            layout.offset_m = c.wall_offset.value
            layout.width_m = c.wall_width.value
            layout.height_m = c.wall_height.value
            layout.yaw_offset_deg = c.wall_yaw.value
            ball = (c.ball_x.value, c.ball_y.value, s.ball_position_m[2])
            try:
                moved = s.replace(ball_position_m=ball, wall=None)
                new = moved.replace(target_m=(0.0, c.target_y.value, c.target_z.value),
                                    wall=layout.to_wall(moved, self.state.wall_thickness_m))
            except ScenarioError as exc:
                for key, value in saved.items():
                    setattr(layout, key, value)
                self.notify_client(event.client, "Not possible", str(exc))
                self.sync_from_scenario()  # put the inputs back on the last good situation
                target = getattr(event, "target", None)
                note = self.notes.get(vi.uuid_of(target))
                if note is not None:
                    note.say(f"**Not possible**: {exc}; kept the last situation.")
                return
            if new == s:
                return
            self.state.set_scenario(new)
        # First the solve on release (so the redrawn card says one is coming, not "Press
        # Solve"), then the redraw; a running solve sees the new version and stops.
        self.worker.resolve_soon()
        self.worker.signal("scenario")

    def on_target_drag(self, handle) -> None:
        s = self.state.scenario
        if not np.all(np.isfinite(np.asarray(handle.position, dtype=np.float64))):
            return  # a crafted drag: nothing to clamp to
        y = float(np.clip(handle.position[1], -s.goal_width_m / 2, s.goal_width_m / 2))
        z = float(np.clip(handle.position[2], 0.0, s.goal_height_m))
        self.c.target_y.value = round(y, 2)
        self.c.target_z.value = round(z, 2)

    def on_pick_scenario(self, event) -> None:
        if self.c.syncing:
            return
        name = self.c.scenario.value
        if name not in self.choices:  # the server's list, not the browser's
            self.notify_client(event.client, "Cannot load the scenario",
                               f"no scenario named {str(name)[:80]!r}")
            return
        try:
            s = load(self.choices[name])
        except ScenarioError as exc:
            self.notify_client(event.client, "Cannot load the scenario", str(exc))
            return
        self.state.set_scenario(s, name)
        self.sync_from_scenario()
        for sync in self.listeners:
            sync()
        self.worker.signal("scenario")

    def on_pick_player(self, event) -> None:
        name = self.c.player.value
        if name != NO_PLAYER and name not in self.players:
            self.notify_client(event.client, "No such player",
                               f"{str(name)[:80]!r} is not a profile")
            return
        with self.state.lock:
            self.state.player = self.players.get(name)
            # New search ranges: the old result no longer answers the question.
            self.state.set_scenario(self.state.scenario)
        self.worker.signal("scenario")

    def add_squad_players(self, profiles: list[PlayerProfile]) -> None:
        """The club's own profiles (the squad database) in the picker, none picked."""
        for profile in profiles:
            self.players.setdefault(profile.name, profile)
        self.c.player.options = [NO_PLAYER, *self.players]

    def add_player(self, profile: PlayerProfile) -> None:
        """A new profile (a calibrated one) in the picker, and picked."""
        self.players[profile.name] = profile
        self.c.player.options = [NO_PLAYER, *self.players]
        self.c.player.value = profile.name  # its callback picks it

    def on_solver_settings(self, event) -> None:
        c = self.c
        problem = solver_settings_problem(c.objective.value, c.method.value,
                                          c.generations.value, c.seed.value, c.ranges.value)
        if problem is not None:  # the server's own bounds, whatever the browser allowed
            self.notify_client(event.client, "Not accepted", problem)
            return
        with self.state.lock:
            self.state.objective = OBJECTIVES[c.objective.value]
            self.state.method = c.method.value
            self.state.generations = int(c.generations.value)
            self.state.seed = int(c.seed.value)
            self.state.ranges = c.ranges.value

    def on_demo(self, event) -> None:
        """Demo starts the demo for every screen; pressed again, it stops it."""
        if self.demo.running:
            self.demo.stop()  # and back to the situation from before it
            self.demo_button.label = "Demo"
            return
        self.demo.start()
        self.demo_button.label = "Stop demo"

    def on_resolve(self, event) -> None:
        value = self.c.resolve.value
        if isinstance(value, bool):
            self.worker.resolve_on_release = value

    def whatif_from_best(self) -> LaunchTerms | None:
        """Set the what-if sliders to the solved kick (when there is one), so the
        coach starts from it, and return its exact terms; None when nothing is solved.

        The sliders show the kick on their steps (0.5 km/h, 10 rpm...), but the first
        flight is the solved kick itself: a needle kick rounded to the sliders can be
        saved, and the coach who has touched nothing must see the solve's outcome."""
        from physics.kick import to_launch_terms

        with self.state.lock:
            best = self.state.best
            s = self.state.scenario
        if best is None:
            return None
        t = to_launch_terms(best.kick, s.ball_position_m, s.target_m)
        c = self.c
        c.syncing = True
        try:
            for handle, value in ((c.speed, t.speed_kmh), (c.launch, t.launch_deg),
                                  (c.azimuth, t.azimuth_deg), (c.spin, t.spin_rpm),
                                  (c.tilt, t.axis_tilt_deg)):
                handle.value = on_slider(handle, value)
        finally:
            c.syncing = False
        return t

    def on_whatif(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        exact = None
        if getattr(event, "target", None) is c.whatif_on and c.whatif_on.value is True:
            exact = self.whatif_from_best()  # start from the solved kick
        with self.state.lock:
            values = (c.speed.value, c.launch.value, c.azimuth.value, c.spin.value, c.tilt.value)
            if not all(finite(v) for v in values):
                self.notify_client(event.client, "Not accepted", "the kick must be numbers")
                return
            if not c.whatif_on.value:
                self.state.manual = None
            elif exact is not None:
                self.state.manual = exact
            else:
                self.state.manual = LaunchTerms(
                    speed_mps=c.speed.value / 3.6, launch_deg=c.launch.value,
                    azimuth_deg=c.azimuth.value, spin_rpm=c.spin.value,
                    axis_tilt_deg=c.tilt.value)
        self.worker.signal("manual")

    def on_play(self, event) -> None:
        with self.state.lock:
            self.state.playing = not self.state.playing
            playing = self.state.playing
        self.c.play.label = "Pause" if playing else "Play"
        self.c.play.icon = viser.Icon.PLAYER_PAUSE if playing else viser.Icon.PLAYER_PLAY

    def on_slow(self, event) -> None:
        speed = SLOW_MOTION.get(self.c.slow.value)
        if speed is None:
            return
        with self.state.lock:
            self.state.slow_motion = speed


def on_slider(handle, value: float) -> float:
    """A value as the slider can show it: inside its range, on its step."""
    v = float(np.clip(value, handle.min, handle.max))
    step = handle.step or 0.0
    if step > 0:
        v = handle.min + round((v - handle.min) / step) * step
        decimals = max(0, -int(math.floor(math.log10(step)))) if step < 1 else 0
        v = round(float(np.clip(v, handle.min, handle.max)), decimals + 1)
    return v


def solver_settings_problem(objective: object, method: object, generations: object,
                            seed: object, ranges: object) -> str | None:
    """Why the Solver folder's values cannot be used, or None."""
    if objective not in OBJECTIVES:
        return f"Objective {str(objective)[:80]!r} is not one of {', '.join(OBJECTIVES)}"
    if method not in METHODS:
        return f"Method {str(method)[:80]!r} is not one of {', '.join(METHODS)}"
    if ranges not in RANGES:
        return f"Search ranges {str(ranges)[:80]!r} is not one of {', '.join(RANGES)}"
    if not finite(generations) or generations != int(generations) \
            or not 1 <= generations <= MAX_GENERATIONS:
        return f"Generations must be a whole number from 1 to {MAX_GENERATIONS:,}"
    if not finite(seed) or seed != int(seed) or not 0 <= seed <= MAX_SEED:
        return f"Seed must be a whole number from 0 to {MAX_SEED:,}"
    return None


def camera_pose(preset: str, s: Scenario) -> tuple[tuple, tuple]:
    """(position, look_at) for a camera preset, framed for a laptop's canvas
    (app/gui/framing.py frames each screen for its own canvas)."""
    return framing.camera_pose(preset, s)
