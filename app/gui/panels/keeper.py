"""The "Keeper & wall" inputs: the goalkeeper (on or off, his profile, where he
stands, how well he reads the curve) and the wall's players (how many, and how
high they jump). Like every GUI callback, these only change the state under its
lock and signal the worker; a new scenario cancels a running solve, which then
solves the new situation (app/gui/worker.py).

viser hands a callback whatever value a client sent, so every value is checked
here (type, finite, range, a known name); a refused one puts the inputs back on
the state's scenario and tells that client why.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import viser

from app.gui.state import AppState, WallLayout
from app.gui.worker import Worker
from physics import keeper as K
from physics import limits
from physics.limits import span
from physics.scenario import Scenario, ScenarioError, Wall

AUTO_PLAYERS = "from the wall's width"
MAX_PLAYERS = 11
DEPTH_MAX_M = limits.KEEPER_OFF_LINE.hi  # no further out than the goal area's edge
JUMP_MAX_CM = limits.WALL_JUMP.hi
DEFAULT_PROFILE = "league"  # the keeper fitted to real free kicks (docs/realism.md)


class Refused(ValueError):
    """A value the panel cannot use; the message is for the coach."""


@dataclass
class SquadLayout(WallLayout):
    """The wall as placed, with its players and jump. app.gui.state.WallLayout does not
    carry them yet and the Target & wall controls rebuild the wall through
    `to_wall`, so this keeps them across a move of the wall (request for the lead
    in /tmp/app_requests.md)."""

    players: int | None = None
    jump_m: float = 0.0

    def to_wall(self, s: Scenario, thickness_m: float) -> Wall | None:
        wall = super().to_wall(s, thickness_m)
        if wall is None:
            return None
        return dataclasses.replace(wall, players=self.players, jump_m=self.jump_m)

    @staticmethod
    def of(layout: WallLayout, wall: Wall | None) -> SquadLayout:
        if isinstance(layout, SquadLayout):
            return layout
        fields = {f.name: getattr(layout, f.name) for f in dataclasses.fields(WallLayout)}
        if wall is not None:  # (also right should WallLayout gain these fields)
            fields.update(players=wall.players, jump_m=wall.jump_m)
        return SquadLayout(**fields)


@dataclass
class KeeperControls:
    keeper_on: viser.GuiCheckboxHandle
    profile: viser.GuiDropdownHandle
    usual: viser.GuiCheckboxHandle
    depth: viser.GuiSliderHandle
    sideways: viser.GuiSliderHandle
    reads: viser.GuiSliderHandle
    players: viser.GuiDropdownHandle
    jump: viser.GuiSliderHandle
    note: viser.GuiMarkdownHandle  # the set-up, written here
    shot: viser.GuiMarkdownHandle  # the shown kick against him, written by the animator
    syncing: bool = False


def number(value: Any, what: str, lo: float, hi: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise Refused(f"{what} must be a number.")
    x = float(value)
    if not (math.isfinite(x) and lo <= x <= hi):
        raise Refused(f"{what} must lie between {lo:g} and {hi:g} {unit}.")
    return x


def flag(value: Any, what: str) -> bool:
    if not isinstance(value, bool):
        raise Refused(f"{what} must be on or off.")
    return value


def choice(value: Any, what: str, options) -> str:
    if not isinstance(value, str) or value not in options:
        raise Refused(f"{what}: unknown choice {str(value)[:40]!r}.")
    return value


def side_words(y_m: float) -> str:
    """A sideways position in the kicker's words (+y is the kicker's right)."""
    if abs(y_m) < 0.05:
        return "in the middle of the goal"
    return f"{abs(y_m):.2f} m to the kicker's {'right' if y_m > 0 else 'left'} of centre"


class KeeperPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None]):
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        self.profiles = {name: K.load_profile(name) for name in K.shipped_keepers()}
        half_w = state.scenario.goal_width_m / 2
        gui = server.gui
        with gui.add_folder("Keeper & wall", expand_by_default=False):
            keeper_on = gui.add_checkbox("Goalkeeper", False,
                                         hint="a keeper who dives for the ball")
            names = list(self.profiles)
            profile = gui.add_dropdown("Keeper", names, initial_value=(
                DEFAULT_PROFILE if DEFAULT_PROFILE in names else names[0]))
            usual = gui.add_checkbox("Usual set-up", True,
                                     hint="on the line to the ball, shading to the side the "
                                          "wall leaves open")
            depth = gui.add_slider("Off his line (m)", 0.0, DEPTH_MAX_M, 0.1,
                                   K.DEFAULT_DEPTH_M)
            sideways = gui.add_slider("Sideways (m)", -half_w, half_w, 0.05, 0.0,
                                      hint="+ is the kicker's right", disabled=True)
            reads = gui.add_slider("Reads the curve (%)", *span(limits.KEEPER_READS_CURVE),
                                   5.0, 60.0,
                                   hint="100: he reads the curve; 0: he expects the ball to "
                                        "fly straight on")
            players = gui.add_dropdown("Players in the wall",
                                       [AUTO_PLAYERS, *map(str, range(1, MAX_PLAYERS + 1))],
                                       initial_value=AUTO_PLAYERS)
            jump = gui.add_slider("Wall jump (cm)", 0.0, JUMP_MAX_CM, 1.0, 0.0,
                                  hint="0: the wall stands; else it jumps at the strike")
            note = gui.add_markdown("")
            shot = gui.add_markdown("")
        self.c = KeeperControls(keeper_on, profile, usual, depth, sideways, reads, players,
                                jump, note, shot)
        for h in (keeper_on, profile, usual, depth, sideways, reads):
            h.on_update(self.on_keeper)
        for h in (players, jump):
            h.on_update(self.on_wall)
        self.sync()

    # ------------------------------------------------------------------ syncing
    def sync(self) -> None:
        """Set the inputs from the state's scenario without treating it as an edit
        (also after a scenario is picked: it brings its own keeper and wall)."""
        c = self.c
        with self.state.lock:
            s = self.state.scenario
            self.state.wall_layout = SquadLayout.of(self.state.wall_layout, s.wall)
            k = s.keeper
            c.syncing = True
            try:
                half_w = s.goal_width_m / 2
                c.sideways.min, c.sideways.max = -half_w, half_w
                c.keeper_on.value = k is not None
                if k is not None:
                    if k.profile.name not in self.profiles:  # a scenario's own profile
                        self.profiles[k.profile.name] = k.profile
                        c.profile.options = list(self.profiles)
                    c.profile.value = k.profile.name
                    c.usual.value = k.offset_m is None
                    c.depth.value = min(DEPTH_MAX_M, max(0.0, k.depth_m))
                    c.sideways.value = round(K.start_y(s, k), 2)
                    c.reads.value = round(100.0 * k.reads, 1)
                else:
                    c.reads.value = round(100.0 * self.profiles[c.profile.value].reads_curve, 1)
                for h in (c.profile, c.usual, c.depth, c.reads):
                    h.disabled = k is None
                c.sideways.disabled = k is None or k.offset_m is None
                layout = self.state.wall_layout
                c.players.value = AUTO_PLAYERS if layout.players is None else str(layout.players)
                c.jump.value = round(100.0 * layout.jump_m, 1)
                c.note.content = describe(s)
            finally:
                c.syncing = False

    # ------------------------------------------------------------------ callbacks
    def on_keeper(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        try:
            on = flag(c.keeper_on.value, "Goalkeeper")
            name = choice(c.profile.value, "Keeper", self.profiles)
            usual = flag(c.usual.value, "Usual set-up")
            depth = number(c.depth.value, "Off his line", 0.0, DEPTH_MAX_M, "m")
            reads = number(c.reads.value, "Reads the curve", *span(limits.KEEPER_READS_CURVE), "%")
            with self.state.lock:
                s = self.state.scenario
                half_w = s.goal_width_m / 2
                side = number(c.sideways.value, "Sideways", -half_w, half_w, "m")
                keeper = None
                if on:
                    profile = self.profiles[name]
                    old = s.keeper
                    if event.target is c.reads:
                        read = reads / 100.0
                    elif old is None or event.target is c.profile:
                        read = None  # a new keeper reads as his profile says
                    else:
                        read = old.reads_curve
                    if read is not None and abs(read - profile.reads_curve) < 1e-9:
                        read = None
                    keeper = K.Keeper(profile, depth_m=depth,
                                      offset_m=None if usual else side, reads_curve=read)
                changed = self.apply(s, s.replace(keeper=keeper))
        except (Refused, ScenarioError) as exc:
            self.refuse(event, str(exc))
            return
        self.done(changed)  # the usual set-up's place, the profile's reading, the note

    def on_wall(self, event) -> None:
        c = self.c
        if c.syncing:
            return
        try:
            picked = choice(c.players.value, "Players in the wall", c.players.options)
            jump_cm = number(c.jump.value, "Wall jump", 0.0, JUMP_MAX_CM, "cm")
            with self.state.lock:
                s = self.state.scenario
                layout = SquadLayout.of(self.state.wall_layout, s.wall)
                players = None if picked == AUTO_PLAYERS else int(picked)
                new = s
                if s.wall is not None:  # with no wall, kept for when it comes back
                    new = s.replace(wall=dataclasses.replace(s.wall, players=players,
                                                             jump_m=jump_cm / 100.0))
                layout.players, layout.jump_m = players, jump_cm / 100.0
                self.state.wall_layout = layout
                changed = self.apply(s, new)
        except (Refused, ScenarioError) as exc:
            self.refuse(event, str(exc))
            return
        self.done(changed)

    def apply(self, old: Scenario, new: Scenario) -> bool:
        """A changed situation (under the state's lock): stale results go, and a
        running solve sees the new version, stops and solves this one."""
        if new == old:
            return False
        self.state.set_scenario(new)
        return True

    def done(self, changed: bool) -> None:
        self.sync()  # the usual set-up's place, the profile's reading, the note
        if changed:
            self.worker.resolve_soon()  # a new keeper or wall changes the kick that beats them
            self.worker.signal("scenario")

    def refuse(self, event, message: str) -> None:
        self.notify_client(getattr(event, "client", None), "Not possible", message)
        self.sync()  # put the inputs back on the last good situation


def describe(s: Scenario) -> str:
    """The keeper's set-up and the wall, in a coach's words."""
    lines = []
    k = s.keeper
    if k is None:
        lines.append("No keeper: an empty goal.")
    else:
        st = K.setup(s, k)
        pr = k.profile
        where = "usual set-up" if k.offset_m is None else "set by you"
        lines.append(
            f"**{pr.name}** keeper, {pr.height_m:.2f} m tall, {k.depth_m:.1f} m off his line, "
            f"{side_words(st.start_xyz_m[1])} ({where}); he reads the curve "
            f"{100 * k.reads:.0f} %. He moves {pr.reaction_s:.2f} s after the strike, "
            f"{pr.occlusion_delay_s:.2f} s later when the wall hides the ball"
            + (" (it does from here)." if st.hidden else "."))
    w = s.wall
    if w is not None:
        jump = (f"jumping {100 * w.jump_m:.0f} cm at the strike, back down after "
                f"{w.jump_duration_s:.2f} s" if w.jump_m > 0 else "standing")
        lines.append(f"Wall: {w.n_players} players, {w.height_m:.2f} m tall, {jump}.")
    return "\n\n".join(lines)
