"""Plays the displayed flight: moves the ball and its velocity and spin arrows
along it, the keeper's dive and the wall's jump with it, in real time or slow
motion, and replays it after a pause. The only writer of the ball, its arrows,
the keeper's pose and the wall's rise."""

from __future__ import annotations

import math
import threading
import time
import traceback
from dataclasses import dataclass

import numpy as np

from app.gui.scene import Scene
from app.gui.state import AppState
from physics import keeper as K
from physics.core.kernels import wall_top
from physics.scenario import Scenario

FRAME_S = 1.0 / 30.0
PAUSE_AT_END_S = 1.0
MAX_LEAN_RAD = math.radians(100.0)  # a dive to a low corner: a little past horizontal
LEAN_IN_M = 0.6  # he leans fully once his centre of mass has travelled this far


def sample(flight, t: float):
    """Position, velocity and spin at time t, linear between the flight's samples."""
    times = flight.times_s
    if t <= times[0]:
        i, a = 0, 0.0
    elif t >= times[-1]:
        i, a = len(times) - 2, 1.0
    else:
        i = int(np.searchsorted(times, t)) - 1
        a = (t - times[i]) / (times[i + 1] - times[i])
    i = max(i, 0)
    j = min(i + 1, len(times) - 1)

    def lerp(x):
        return (1 - a) * x[i] + a * x[j]

    return lerp(flight.positions_m), lerp(flight.velocities_mps), lerp(flight.spins_rad_s)


def turned(flight) -> np.ndarray:
    """How far the ball has turned about its spin axis (rad) at each sample: the
    integral of |spin| over time (trapezoids), so spin decay shows too."""
    times = np.asarray(flight.times_s, dtype=np.float64)
    rate = np.linalg.norm(np.asarray(flight.spins_rad_s, dtype=np.float64), axis=1)
    return np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(times))])


@dataclass(frozen=True)
class Opponents:
    """The keeper and the wall against one shown flight (or none): judged once,
    then posed at any time after the strike."""

    scenario: Scenario
    flight: object | None  # physics.flight.Flight
    params: np.ndarray
    setup: K.Setup | None
    read_yz_m: tuple[float, float] | None  # where he reads the ball; None: no flight
    save_s: float | None  # when he stops the ball; None: he does not
    margin_m: float | None  # inside his reach (+) or beyond it (-)
    path: np.ndarray | None = None  # his tracked centre of mass: t, y, z (physics/core/tracking.py)

    @staticmethod
    def plan(s: Scenario, flight) -> Opponents:
        st, read, save, margin, path = None, None, None, None, None
        if s.keeper is not None:
            st = K.setup(s, s.keeper)
            judged = K.judge_flight(s, flight) if flight is not None else None
            if judged is not None:
                st, j = judged
                read = (float(j.read_yz_m[0, 0]), float(j.read_yz_m[0, 1]))
                margin = float(j.margin_m[0])
                path = j.path
                if bool(j.saved[0]):
                    save = float(j.time_s[0])
        return Opponents(s, flight, s.params(), st, read, save, margin, path)

    def describe(self) -> str:
        """The shown kick against the keeper, in a coach's words."""
        if self.setup is None:
            return ""
        st = self.setup
        lines = [f"Keeper moves {st.onset_s:.2f} s after the strike"
                 + (" (the wall hides the ball from him)." if st.hidden else ".")]
        if self.flight is not None and self.read_yz_m is not None:
            if self.save_s is not None:
                lines.append(f"The shown kick: **saved** {self.save_s:.2f} s after the strike "
                             f"({100 * self.margin_m:.0f} cm inside his reach).")
            elif self.flight.outcome == "goal":
                lines.append(f"The shown kick: **beats the keeper** by "
                             f"{-100 * self.margin_m:.0f} cm.")
            else:
                lines.append(f"The shown kick: {self.flight.outcome}, not on target.")
        return " ".join(lines)

    def wall_rise_m(self, t: float) -> float:
        if self.scenario.wall is None:
            return 0.0
        return float(wall_top(self.params, t)) - self.scenario.wall.height_m

    def keeper_pose(self, t: float) -> dict | None:
        """What Figures.pose_keeper takes at time t (None: no keeper)."""
        st = self.setup
        if st is None:
            return None
        pr = st.profile
        start = st.start_xyz_m
        bx, by, _ = self.scenario.ball_position_m
        facing = math.atan2(by - start[1], bx - start[0])  # square to the ball
        common = {"height_m": pr.height_m, "com_fraction": pr.com_fraction, "yaw_rad": facing}
        if self.read_yz_m is None:  # nothing to read: set, hands ready
            return {**common, "com_m": start, "lean_rad": 0.0, "hand_m": start, "extend": 0.0}
        p = K.pose(st, self.read_yz_m, t, self.path)
        travel = p["travel_m"][0]
        # Towards the read point, as pose's own lean, but eased in with his travel
        # (pose turns it on at once past 5 cm), and no further than a full dive.
        dy, dz = self.read_yz_m[0] - start[1], self.read_yz_m[1] - start[2]
        lean = float(np.clip(math.atan2(dy, dz), -MAX_LEAN_RAD, MAX_LEAN_RAD))
        lean *= min(1.0, travel / LEAN_IN_M)
        extend = float(np.clip((t - st.onset_s) / max(pr.dive_rise_s, 1e-3), 0.0, 1.0))
        return {**common, "com_m": p["com_m"], "lean_rad": lean, "hand_m": p["hand_m"],
                "extend": extend}


def safe_plan(s: Scenario, flight) -> Opponents:
    """The plan, or one without the keeper's dive if he cannot be judged: the ball
    must keep playing whatever the keeper model says."""
    try:
        return Opponents.plan(s, flight)
    except Exception:  # noqa: BLE001 - shown, and the replay goes on
        traceback.print_exc()
        return Opponents(s, flight, s.params(), None, None, None, None)


class Animator(threading.Thread):
    def __init__(self, state: AppState, scene: Scene):
        super().__init__(name="freekick-animator", daemon=True)
        self.state = state
        self.scene = scene
        self._halt = threading.Event()
        self.frames = 0
        self.opponents: Opponents | None = None  # read by the tests and the keeper panel
        self.clock = 0.0  # flight time shown
        self.note = None  # the Keeper & wall panel's markdown on the shown kick, if any
        # Called after each frame with (position, velocity, scenario): the follow camera.
        self.on_frame: list = []
        self._turns: tuple[object, np.ndarray] | None = None  # (flight, turned(flight))
        # Set once the kernels are ready (the worker's `ready`): the keeper's judgement
        # and the wall's jump are kernels, which must not compile in this process while
        # the warm-up child does. Until then the shown kick is drawn, the ball at rest.
        self.kernels: threading.Event | None = None

    def stop(self) -> None:
        """Stop, and wait for the frame in flight, so that nothing is sent to a
        server that is stopping."""
        self._halt.set()
        if self.is_alive() and threading.current_thread() is not self:
            self.join(timeout=1.0)

    def run(self) -> None:
        serial = -1
        last = time.perf_counter()
        while not self._halt.wait(FRAME_S):
            now = time.perf_counter()
            dt, last = now - last, now
            if self.kernels is not None and not self.kernels.is_set():
                continue
            with self.state.lock:
                flight = self.state.display
                playing = self.state.playing
                speed = self.state.slow_motion
                s = self.state.scenario
                if self.state.display_serial != serial:
                    serial = self.state.display_serial
                    self.clock = 0.0
            if flight is not None and len(flight.times_s) < 2:
                flight = None
            opp = self.opponents
            if opp is None or opp.scenario is not s or opp.flight is not flight:
                opp = self.opponents = safe_plan(s, flight)
                if self.note is not None:
                    self.note.content = opp.describe()
            if flight is None:
                self.show(opp, 0.0, s.ball_position_m, (0, 0, 0), (0, 0, 0))
                continue
            end = flight.t_s if opp.save_s is None else min(opp.save_s, flight.t_s)
            if playing:
                self.clock += dt * speed
                if self.clock > end + PAUSE_AT_END_S * speed:
                    self.clock = 0.0  # replay
            t = min(self.clock, end)  # a saved ball stops in his hands
            r, v, w = sample(flight, t)
            if self._turns is None or self._turns[0] is not flight:
                self._turns = (flight, turned(flight))
            angle = float(np.interp(t, flight.times_s, self._turns[1]))
            axis = w
            if t >= end and opp.save_s is not None:
                v, w = np.zeros(3), np.zeros(3)  # in his hands, turned as it arrived
            self.show(opp, t, r, v, w, angle, axis)
            self.frames += 1

    def show(self, opp: Opponents, t: float, r, v, w, angle: float = 0.0,
             axis=None) -> None:
        """One frame: the ball (turned `angle` about its spin axis), the keeper and the
        wall at t, sent together."""
        pose = opp.keeper_pose(t)
        with self.scene.server.atomic():
            self.scene.place_ball(r, v, w, angle, axis)
            if pose is not None:
                self.scene.figures.pose_keeper(**pose)
            self.scene.figures.lift_wall(opp.wall_rise_m(t))
        for listener in self.on_frame:
            try:
                listener(r, v, opp.scenario)
            except Exception:  # noqa: BLE001 - a screen gone mid-frame: the ball plays on
                traceback.print_exc()
