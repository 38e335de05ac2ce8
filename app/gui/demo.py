"""A live demo for an audience: famous free kicks reconstructed in the model, then
live solves of situations, each replayed with the follow camera, in a loop.

A famous kick is reconstructed from published figures (docs/app.md lists them
with their sources): where the ball was, where it went in, the wall, and the
speed (and spin, or how it curled) where a figure was published. The model then
solves the rest: the kick with that speed and curl that goes where the ball went.
What no source gives (the ball's exact place across the pitch, the height it
went in at, a speed nobody measured) is an estimate, and the card says so.

The demo's thread only sequences; the worker (the one owner of the solver and
the numba kernels) reconstructs and solves, as for any other screen's request.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from physics.scenario import Scenario
from physics.setpiece import free_kick_from
from physics.solvers import Result, solve

RPM_TO_RAD_S = 2.0 * math.pi / 60.0
KNUCKLE_MAX_RPM = 150.0
YARD_M = 0.9144
MPH_KMH = 1.609344


@dataclass(frozen=True)
class FamousKick:
    title: str  # "Roberto Carlos v France, 1997"
    ball_xy_m: tuple[float, float]  # + y is the kicker's right
    target_m: tuple[float, float, float]  # where it went in (on the goal line)
    speed_kmh: float | None  # published, or None: solved
    spin_rpm: float | None  # published, or None: solved
    curl: str  # "left", "right" or "knuckle"
    wall_players: int
    figures: str  # the published figures, in words, with their sources
    estimates: str  # what is estimated here
    keeper_reads: float | None = None  # how much of the curve the keeper read (None: his)
    keeper_still: bool = False  # the keeper did not move (published): no onset in time


FAMOUS = (
    FamousKick(
        "Roberto Carlos v France, 1997",
        ball_xy_m=(35.0, 0.0), target_m=(0.0, 3.35, 2.0), speed_kmh=136.7, spin_rpm=None,
        curl="left", wall_players=4,
        figures="35 m out (Dupeux, Le Goff, Quere & Clanet, New J. Phys. 12, 093004, "
                "2010); 136.7 km/h (widely reported); outside of the left foot, wide of "
                "the wall to the right, curling back in off the right-hand post; four in "
                "the wall (Sky Sports, 2017); Barthez did not move",
        estimates="the ball central; the height it went in at (2 m: lower, the model's "
                  "keeper, standing where the usual set-up puts him, reaches it); its "
                  "spin (solved); the keeper reads none of the curve and, as Barthez, "
                  "does not move",
        keeper_reads=0.0, keeper_still=True),
    FamousKick(
        "David Beckham v Greece, 2001",
        ball_xy_m=(30 * YARD_M, 0.0), target_m=(0.0, -3.1, 2.15),
        speed_kmh=72 * MPH_KMH, spin_rpm=400.0, curl="left", wall_players=4,
        figures="about 30 yards out, central, four in the Greek wall, over it into the "
                "top-left corner (match reports); a Beckham free kick leaves his foot at "
                "72 mph with 400 rpm of sidespin (M. Carre, University of Sheffield, "
                "quoted by the Irish Times)",
        estimates="Carre's figures are for a Beckham free kick, not said to be this one; "
                  "the spot in the corner"),
    FamousKick(
        "Cristiano Ronaldo v Portsmouth, 2008",
        ball_xy_m=(25 * YARD_M, 5.0), target_m=(0.0, -3.0, 2.1), speed_kmh=None,
        spin_rpm=None, curl="knuckle", wall_players=4,
        figures="25 yards out, right of centre, over the wall into the top left-hand "
                "corner (Daily Mail, 31 January 2008); struck with almost no spin, the "
                "'knuckleball'",
        estimates="how far right of centre (5 m), the wall (four), the speed (solved, "
                  f"with under {KNUCKLE_MAX_RPM:.0f} rpm of spin)"),
)

# Live solves between the famous kicks: spots a coach asks about (x out, y across).
LIVE_SPOTS = ((20.0, -8.0), (24.0, 6.0), (18.0, 0.0), (28.0, -3.0))


def famous_scenario(base: Scenario, fk: FamousKick) -> Scenario:
    s = free_kick_from(base, fk.ball_xy_m, fk.target_m)
    if s.wall is not None:
        s = s.replace(wall=dataclasses.replace(s.wall, players=fk.wall_players))
    if s.keeper is not None and fk.keeper_reads is not None:
        s = s.replace(keeper=dataclasses.replace(s.keeper, reads_curve=fk.keeper_reads))
    if s.keeper is not None and fk.keeper_still:
        # His onset at the profile's latest (1 s): after the ball has crossed the line.
        still = dataclasses.replace(s.keeper.profile, reaction_s=1.0, occlusion_delay_s=0.0)
        s = s.replace(keeper=dataclasses.replace(s.keeper, profile=still))
    return s.replace(name="demo", description=fk.title)


def famous_bounds(s: Scenario, fk: FamousKick) -> np.ndarray:
    """The search narrowed to the published figures: speed within 1 %, spin within
    10 %, the spin axis on the side that curls the ball the way it went."""
    b = s.search.bounds()
    if fk.speed_kmh is not None:
        v = fk.speed_kmh / 3.6
        b[0] = (0.99 * v, 1.01 * v)
    if fk.curl == "knuckle":
        b[4] = (0.0, KNUCKLE_MAX_RPM * RPM_TO_RAD_S)
    elif fk.spin_rpm is not None:
        w = fk.spin_rpm * RPM_TO_RAD_S
        b[4] = (0.9 * w, 1.1 * w)
    if fk.curl == "left":  # an axis pointing up curls the ball to the kicker's left
        b[7] = (0.3, 1.0)
    elif fk.curl == "right":
        b[7] = (-1.0, -0.3)
    if fk.curl in ("left", "right") and fk.spin_rpm is None:
        # A kick published as curling is not a knuckle ball: its solved spin stays
        # above the knuckle range, whatever the wall (a six-man wall jumping 35 cm
        # let the solver find a 140 rpm kick to Roberto Carlos's spot).
        b[4] = (max(b[4][0], 2.0 * KNUCKLE_MAX_RPM * RPM_TO_RAD_S), b[4][1])
    return b


def reconstruct(base: Scenario, fk: FamousKick, seed: int = 0,
                cancel: threading.Event | None = None) -> tuple[Scenario, Result]:
    """The famous kick in the model: its situation, and the kick the solver finds
    within the published figures."""
    s = famous_scenario(base, fk)
    return s, solve(s, "default", seed=seed, bounds=famous_bounds(s, fk), cancel=cancel)


def famous_note(fk: FamousKick) -> str:
    return (f"**Demo: {fk.title}**, reconstructed in the model.\n\n"
            f"- Published: {fk.figures}.\n- Estimated here: {fk.estimates}.")


@dataclass
class Item:
    kind: str  # "famous", "live" or "restore" (the situation from before the demo)
    famous: FamousKick | None = None
    spot: tuple[float, float] | None = None
    scenario: Scenario | None = None  # restore: the situation to go back to


def programme() -> list[Item]:
    """One round of the demo: a famous kick, then a live solve, in turn."""
    items: list[Item] = []
    for i, fk in enumerate(FAMOUS):
        items.append(Item("famous", famous=fk))
        items.append(Item("live", spot=LIVE_SPOTS[i % len(LIVE_SPOTS)]))
    return items


class Demo:
    """Cycles through `programme()` until stopped. `show(item)` hands an item to the
    worker and returns at once; `shown()` says when the worker has put it on screen;
    each is then replayed for `hold_s` seconds (slow motion, follow camera)."""

    def __init__(self, show: Callable[[Item], None], shown: threading.Event,
                 set_camera: Callable[[str, object], None], state, hold_s: float = 9.0):
        self.show = show
        self.shown = shown
        self.set_camera = set_camera
        self.state = state
        self.hold_s = hold_s
        self.stopping = threading.Event()
        self.thread: threading.Thread | None = None
        self.played: list[str] = []  # titles shown so far (tests, the note)
        self._saved_slow = 1.0
        self._saved_scenario: Scenario | None = None

    @property
    def running(self) -> bool:
        return self.thread is not None and self.thread.is_alive()

    def start(self) -> bool:
        if self.running:
            return False
        self.stopping.clear()
        with self.state.lock:
            self._saved_slow = self.state.slow_motion
            self._saved_scenario = self.state.scenario  # the coach's, back at the end
            self.state.slow_motion = 0.5
            self.state.playing = True
        self.set_camera("Follow the ball", None)
        self.thread = threading.Thread(target=self.run, name="freekick-demo", daemon=True)
        self.thread.start()
        return True

    def stop(self) -> None:
        self.stopping.set()
        if self.thread is not None and self.thread is not threading.current_thread():
            self.thread.join(timeout=30)
        with self.state.lock:
            self.state.slow_motion = self._saved_slow
        if self._saved_scenario is not None:
            self.show(Item("restore", scenario=self._saved_scenario))
            self._saved_scenario = None
        self.set_camera("Behind the ball", None)

    def wait_shown(self, timeout_s: float) -> bool:
        """Whether the worker put the item on screen in time (and no one stopped us)."""
        deadline = time.monotonic() + timeout_s
        while not self.shown.wait(0.2):
            if self.stopping.is_set() or time.monotonic() > deadline:
                return False
        return not self.stopping.is_set()

    def run(self) -> None:
        while not self.stopping.is_set():
            for item in programme():
                if self.stopping.is_set():
                    return
                self.shown.clear()
                self.show(item)
                # A famous kick is solved in a second or two; a live solve streams.
                if not self.wait_shown(120.0):
                    continue
                self.played.append(item.famous.title if item.famous else
                                   f"live solve from {item.spot[0]:.0f} m")
                if self.stopping.wait(self.hold_s):
                    return
