"""The one worker thread: it owns the solver and every parallel numba kernel,
and writes the scene's geometry, flights and solver panels.

GUI callbacks never do this work; they change the state and call `signal`.
Signals are coalesced flags, so a burst of slider events costs one update.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable

from app.gui.state import AppState, WallLayout
from physics.chance import evaluate
from physics.coaching.session import Session, fly_session
from physics.flight import simulate
from physics.kick import from_launch_terms
from physics.solvers import Progress, SolverError, budget_for, solve

ROBUSTNESS_COPIES = 2000

# No solve from a screen runs longer than this, whatever Generations says.
SOLVE_TIME_LIMIT_S = 300.0
PUBLISH_PERIOD_S = 1.0 / 30.0  # viser sends at about 60 Hz; 30 Hz is smooth and cheap
# A moved target, wall or ball is solved once the screens have been quiet this long
# (a dragged slider sends about 60 updates a second; its release is the last one).
RESOLVE_QUIET_S = 0.3


def release_memory() -> None:
    """Hand freed memory back to the system after a video job: glibc keeps the
    arenas its threads used (decoded frames, the stills' median), and the server
    would hold them until it stops. Elsewhere (no glibc) a no-op."""
    import ctypes
    import gc

    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


class Worker(threading.Thread):
    def __init__(self, state: AppState, view, notify: Callable[[str, str], None]):
        super().__init__(name="freekick-worker", daemon=True)
        self.state = state
        self.view = view  # app.gui.view.View: scene + panels
        self.notify = notify
        self._cond = threading.Condition()
        self._flags: set[str] = set()
        self._stopped = False
        self.cancel = threading.Event()
        self.ready = threading.Event()
        self.publishes = 0
        self._last_publish = 0.0
        self.last_result = None
        self.solved_listeners: list[Callable[[], None]] = []  # called after each solve
        # Called with (fit, problem, client) when a ball calibration ends (app/gui/panels/air.py).
        self.ball_listeners: list[Callable[[object, str | None, object], None]] = []
        self._ball_fit_client = None  # the screen that asked for the calibration
        self.resolve_on_release = True  # a moved situation solves itself (Target & wall)
        self._resolve_due: float | None = None  # perf_counter time of a solve on release
        self.resolves = 0  # solves started on release (tests, benchmarks)
        self._solve_version = -1  # the situation the last solve started on
        self.demo_item = None  # app.gui.demo.Item the demo asked to show next
        self.demo_shown = threading.Event()  # set when that item is on screen
        self._demo_solve = False  # the solve running is the demo's (not saved)
        self._video_job: Callable[[], None] | None = None  # app/gui/panels/video.py's next job
        # A video job reads this between frames and fit stages (Stop, Stop measuring).
        self.video_cancel = threading.Event()
        self.video_running = threading.Event()  # a clip is read or measured right now
        self._defend_job: Callable[[], tuple | None] | None = None  # the Defend panel's
        # Compile the kernels in a child process (app/gui/warmup.py) so that the server
        # stays free to draw meanwhile; `freekick serve` sets it, in-process tests need not.
        self.warm_in_child = False
        self.warm_started = 0.0  # time.monotonic() when the warm-up began
        # The opening situation (app/gui/opening.py): its key and version, and the
        # record drawn for it before the kernels were ready (None: it is solved).
        self.opening_key: str | None = None
        self.opening_version = -1
        self.opening = None
        self.opened = threading.Event()  # the drawn opening kick flown again (or none)

    # -- called from any thread
    def signal(self, what: str) -> None:
        """'scenario', 'manual', 'compare', 'session', 'robustness' or 'solve'."""
        with self._cond:
            self._flags.add(what)
            self._cond.notify()

    def request_solve(self) -> bool:
        """Start a solve unless one runs (the button's `disabled` is only shown in the
        browser, so the server refuses a second click itself)."""
        with self.state.lock:
            if self.state.solving:
                return False
            self.state.solving = True
        self.cancel.clear()
        if self.video_running.is_set():  # the one worker is on a clip: say why it waits
            self.notify("The solve waits", "A kick is being measured from a video; the "
                        "solve starts when it ends (Measured kicks > From video > Stop "
                        "measuring ends it now).")
        self.signal("solve")
        return True

    def resolve_soon(self) -> None:
        """The situation moved: solve it once the screens are quiet (a burst of slider
        updates is one solve). A solve running meanwhile goes stale and restarts itself."""
        if not self.resolve_on_release:
            return
        with self._cond:
            self._resolve_due = time.perf_counter() + RESOLVE_QUIET_S
            self.view.pending = True
            self._cond.notify()

    def _resolve_if_due(self) -> None:
        with self._cond:  # taken and cleared at once: a change meanwhile re-arms it
            due = self._resolve_due
            if due is None or time.perf_counter() < due:
                return
            self._resolve_due = None
            self.view.pending = False
        if not self.ready.is_set():
            return
        with self.state.lock:
            if self.state.version == self._solve_version:
                return  # a solve already started on this situation (a stale restart)
        if self.request_solve():
            self.resolves += 1

    def calibrate_ball(self, client) -> None:
        """Fit the ball to the session's observed kicks (on this thread: it flies batches
        on the parallel kernels, which one thread at a time may call)."""
        with self._cond:
            self._ball_fit_client = client
        self.signal("calibrate_ball")

    def run_video(self, job: Callable[[], None]) -> None:
        """Decode or measure a clip (Measured kicks > From video) on this thread: never
        on a screen's callback. A newer job replaces one not yet started."""
        with self._cond:
            self._video_job = job
        self.signal("video")

    def do_video(self) -> None:
        with self._cond:
            job, self._video_job = self._video_job, None
        if job is None:
            return
        self.video_cancel.clear()
        self.video_running.set()
        try:
            job()
        finally:
            self.video_running.clear()
            release_memory()  # a 4K clip's frames: back to the system, not kept

    def run_defend(self, job: Callable[[], tuple | None]) -> None:
        """Search the defence (app/gui/panels/defend.py) on this thread: it solves on the
        parallel kernels. The job returns (scenario, kick, words) to show, or None."""
        with self._cond:
            self._defend_job = job
        self.signal("defend")

    def do_defend(self) -> None:
        with self._cond:
            job, self._defend_job = self._defend_job, None
        shown = job() if job is not None else None
        if shown is None:
            return
        s, kick, words = shown
        self._move_to(s)  # the wall and the keeper where the search put them
        flight = simulate(s, kick)
        with self.state.lock:
            self.state.best = flight
        self.view.show_defence_kick(s, flight, words)
        self.state.show(flight)
        self.do_robustness()

    def request_cancel(self) -> None:
        self.cancel.set()
        self.video_cancel.set()

    def stop(self) -> None:
        self.cancel.set()
        with self._cond:
            self._stopped = True
            self._cond.notify()

    # -- the worker thread
    def run(self) -> None:
        self.warm_started = time.monotonic()
        self.say_warming(0.0)
        if self.warm_in_child:
            from app.gui.warmup import warm_in_child

            warm_in_child(self.say_warming, stopped=lambda: self._stopped)
        self.warm_up()  # after the child: loads the compiled kernels in a second or two
        self.ready.set()
        with self.state.lock:
            queued = self.state.solving
        self.view.say_status("Solving..." if queued else "Ready.")
        while True:
            with self._cond:
                while not self._flags and not self._stopped:
                    if self._resolve_due is None:
                        self._cond.wait()
                        continue
                    wait = self._resolve_due - time.perf_counter()
                    if wait <= 0:
                        break
                    self._cond.wait(wait)
                if self._stopped:
                    return
                flags, self._flags = self._flags, set()
            if not flags:  # quiet long enough: solve the moved situation (outside the
                self._resolve_if_due()  # condition: request_solve takes the state's lock)
                continue
            for what in ("opening", "scenario", "manual", "compare", "session", "robustness",
                         "calibrate_ball", "video", "solve", "atlas_pick", "atlas", "demo",
                         "defend"):
                if what in flags:
                    try:
                        getattr(self, f"do_{what}")()
                    except Exception as exc:  # the app must keep working
                        traceback.print_exc()
                        self.notify("Something went wrong", f"{type(exc).__name__}: {exc}")
                        self.finish_solve()
            self._resolve_if_due()

    def say_warming(self, elapsed_s: float) -> None:
        """The panel's words while the kernels compile, with a Solve queued meanwhile."""
        from app.gui.warmup import FIRST_START_WORDS

        with self.state.lock:
            queued = self.state.solving
        so_far = f" ({elapsed_s:.0f} s so far)" if elapsed_s >= 1 else ""
        text = f"Getting the solver ready: {FIRST_START_WORDS}{so_far}."
        if queued:
            text += " **Solve is queued**: it starts as soon as the solver is ready."
        elif self.opening is not None:
            text += " The kick shown is this situation's solved kick."
        self.view.say_status(text)

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) every kernel before a user waits."""
        from app.gui.warmup import warm_kernels

        warm_kernels(self.state.scenario)

    def do_opening(self) -> None:
        """The kick drawn at start (app/gui/opening.py), flown again now that the kernels
        are ready: the same flight keeps it (its chance measured again), another one
        (the physics changed since it was made) is replaced by a solve."""
        from app.gui.opening import same_flight

        try:
            opening = self.opening
            with self.state.lock:
                s = self.state.scenario
                current = self.state.version == self.opening_version
            if opening is None or not current:
                return
            if not same_flight(simulate(s, opening.flight.kick), opening.flight):
                print("freekick: the opening kick no longer flies as recorded; solving it",
                      flush=True)
                self.request_solve()
                return
            self.do_robustness()
        finally:
            self.opened.set()

    def cache_opening(self, s, result, version: int) -> None:
        """The opening situation solved with the app's first settings: kept as the next
        start's opening kick (app/gui/opening.py)."""
        from app.gui.opening import METHOD, SEED, Opening, save_cache

        with self.state.lock:
            plain = (self.opening_key is not None and version == self.opening_version
                     and self.state.version == version and self.state.player is None
                     and self.state.objective == "needle" and self.state.method == METHOD
                     and self.state.seed == SEED and self.state.ranges == "scenario"
                     and self.state.generations == s.ga.generations)
            r = self.state.robustness
        if not plain or "cancelled" in result.stop_reasons or self._demo_solve:
            return
        save_cache(Opening(key=self.opening_key, flight=result.flight, robustness=r,
                           seconds=result.seconds, evaluations=result.evaluations,
                           generations=result.generations, source="cache"))

    def do_scenario(self) -> None:
        with self.state.lock:
            s = self.state.scenario
        self.view.show_scenario(s)
        self.fly_manual()
        self.do_compare()
        self.do_session()

    def do_robustness(self) -> None:
        """The best kick's chance of scoring under the picked player's scatter."""
        with self.state.lock:
            s = self.state.solve_scenario()
            # No player picked: the default taker (the league's), named as such.
            player = self.state.player or self.state.default_taker
            best = self.state.best
            seed = self.state.seed
            version = self.state.version
        if player is None or best is None:
            with self.state.lock:
                self.state.robustness = None
            self.view.show_robustness(None, None, player)
            return
        r = evaluate(s, best.kick, player.scatter, n=ROBUSTNESS_COPIES, seed=seed)
        with self.state.lock:
            if self.state.version != version:
                return
            self.state.robustness = r
            needle = self.state.needle_robustness
            default = self.state.player is None
        self.view.show_robustness(r, needle, player, default)

    def do_session(self) -> None:
        """Fly the measured kicks and compare each with the best kick."""
        with self.state.lock:
            s = self.state.scenario
            kicks = list(self.state.measured)
            errors = list(self.state.session_errors)
            best = self.state.best
        optimum, note = (self.his_optimum(s, kicks, best.kick) if best is not None and kicks
                         else (None, ""))
        flown = fly_session(s, Session(kicks, errors), optimum)
        # Drawn before it is stored, so whoever sees the new state.flown (an export, a test)
        # also finds the panel already saying it.
        self.view.show_session(flown, errors, note)
        with self.state.lock:
            self.state.flown = flown

    def his_optimum(self, s, kicks, best):
        """The optimum of the player's own kind of kick (physics/coaching/session.py): a
        solve in a box around his mean kick, against the same wall and keeper, and a
        note on the solved kick (`best`, of any kind) when it scores more by a margin;
        solved again only when the situation, the ranges or the session changed."""
        from app.gui.card import kind_of_kick
        from physics.coaching.session import BETTER_BY, his_kind_bounds, mean_kick
        from physics.kick import to_launch_terms

        with self.state.lock:
            base = self.state.search_bounds()
            seed = self.state.seed
            taker = self.state.player or self.state.default_taker
        # The kicks and the kick by identity (the state keeps the same objects), the
        # scenario too: the cache holds them, so their ids stay theirs.
        key = (tuple(id(k) for k in kicks), id(best), base.tobytes(), seed)
        cached = getattr(self, "_his_optimum", None)
        if cached is not None and cached[0] is s and cached[1] == key:
            return cached[3], cached[4]
        bounds = his_kind_bounds(mean_kick(s, kicks), base)
        kick = solve(s, "default", seed=seed, bounds=bounds, report_copies=10).kick
        note = ""
        if taker is not None:
            p_his = evaluate(s, kick, taker.scatter, n=ROBUSTNESS_COPIES, seed=seed).p_goal
            p_best = evaluate(s, best, taker.scatter, n=ROBUSTNESS_COPIES, seed=seed).p_goal
            if p_best - p_his >= BETTER_BY:
                t = to_launch_terms(best, s.ball_position_m, s.target_m)
                kind, curl = kind_of_kick(t.spin_rpm, t.axis_tilt_deg)
                note = (f"A {kind}{f' ({curl})' if curl else ''} scores more from here: the "
                        f"solved kick, {t.speed_kmh:.0f} km/h, {t.spin_rpm:.0f} rpm, scores "
                        f"{100 * p_best:.0f} % for {taker.name} against {100 * p_his:.0f} % "
                        "for the best kick of his own kind.")
        self._his_optimum = (s, key, (list(kicks), best), kick, note)
        return kick, note

    def do_manual(self) -> None:
        if self.fly_manual():
            self.do_compare()

    def fly_manual(self) -> bool:
        """Fly and show the what-if kick; whether there is one."""
        with self.state.lock:
            terms = self.state.manual
            s = self.state.scenario
        if terms is None:
            self.view.show_manual(None)
            return False
        flight = simulate(s, from_launch_terms(terms, s.ball_position_m, s.target_m))
        self.view.show_manual(flight, s)
        self.state.show(flight)
        return True

    def do_compare(self) -> None:
        """Overlay the shown kick flown with the other aerodynamic model."""
        with self.state.lock:
            s = self.state.scenario
            flight = self.state.display
            on = self.state.compare_models
        if not on or flight is None:
            self.view.show_comparison(None, "" if not on else
                                      "Solve, or fly a what-if kick, to compare the models.")
            return
        other_model = "paper" if s.aero != "paper" else "measured"
        other = simulate(s.replace(aero=other_model), flight.kick)
        self.view.show_comparison(other, comparison_text(s.aero, flight, other_model, other))

    def do_solve(self) -> None:
        """One solve, whatever the objective: the pipeline of physics/solvers streams
        the best kick so far (for the forgiving objective, the needle stage first)."""
        with self.state.lock:
            objective = self.state.objective
            player = self.state.player
            s = self.state.solve_scenario() if objective == "forgiving" else self.state.scenario
            version = self.state.version
            self._solve_version = version
            method, seed, gens = self.state.method, self.state.seed, self.state.generations
            bounds = None if objective == "forgiving" else self.state.search_bounds()
            self.state.history = []
            self.state.needle_robustness = None
        if objective == "forgiving" and player is None:
            self.notify("Pick a player", "The forgiving objective needs a player profile "
                        "(Ball & scenario > Player): whose scatter should the kick forgive?")
            self.finish_solve()
            return
        self.view.set_solving(True)
        self._last_publish = 0.0
        stage = ["needle"]

        def due() -> bool:
            return time.perf_counter() - self._last_publish >= PUBLISH_PERIOD_S

        def on_progress(p: Progress) -> None:
            if self.state.version != version:
                self.cancel.set()  # the situation changed: this solve is stale
                return
            with self.state.lock:
                if p.stage != stage[0]:  # a new stage plots its own curve
                    stage[0] = p.stage
                    self.state.history = []
                if p.best_score is None:
                    self.state.history.append((p.generation, p.best_cost,
                                               p.population_mean_cost))
                else:  # forgiving: the share of copies that miss
                    self.state.history.append((p.generation, max(1.0 - p.best_score, 1e-6),
                                               float("nan")))
                history = list(self.state.history)
            if p.trajectory is not None:
                self._last_publish = time.perf_counter()
                self.publishes += 1
                self.view.show_progress(p, history, s)

        try:
            result = solve(s, method, seed=seed,
                           budget=budget_for(s, method, gens, seconds=SOLVE_TIME_LIMIT_S),
                           objective=objective, player=player if objective == "forgiving"
                           else None, bounds=bounds, callback=on_progress,
                           want_trajectory=due, cancel=self.cancel)
        except SolverError as exc:
            self.notify("Cannot solve", str(exc))
            result = None
        # A stopped forgiving solve has no forgiving kick to show; a stopped needle
        # solve shows its best kick so far.
        stopped = result is not None and "cancelled" in result.stop_reasons
        if self.ended_without_result(result is None or (objective == "forgiving" and stopped),
                                     version):
            return
        self.last_result = result
        with self.state.lock:
            self.state.best = result.flight
            self.state.needle_robustness = result.needle_robustness
        self.view.show_result(s, result, list(self.state.history), method)
        self.state.show(result.flight)
        self.do_compare()
        self.do_robustness()
        self.do_session()
        self.cache_opening(s, result, version)
        for listener in ([] if self._demo_solve else self.solved_listeners):
            # e.g. the squad database's recorder (a demo's live solve is not a session's)
            try:
                listener()
            except Exception as exc:  # a listener must not stop the app's solves
                print(f"freekick: after a solve: {type(exc).__name__}: {exc}", flush=True)
        self.finish_solve()

    def do_atlas(self) -> None:
        """One block of the atlas being computed, then the layer redrawn; the next
        block is queued behind whatever else the screens asked for meanwhile."""
        from physics.coaching.atlas import solve_block

        with self.state.lock:
            job = self.state.atlas
            block = job.todo.pop(0) if job is not None and job.todo else None
        if job is None:
            self.view.show_atlas(None, 1.0)
            return
        if block is not None:
            rows = solve_block(job.base, job.player, block, job.settings.seed)
            with self.state.lock:
                if self.state.atlas is not job or job.cancelled:
                    return  # stopped or replaced while this block ran
                job.rows.extend(rows)
                more = bool(job.todo)
            if more:
                self.signal("atlas")
        shown = self.view.atlas_shown()
        self.view.show_atlas(job.rows if shown else None, job.settings.spacing_m)
        self.view.atlas_progress(job)

    def do_atlas_pick(self) -> None:
        """A tapped atlas spot: the ball goes there (standard wall, the keeper's usual
        set-up) and its most forgiving kick is shown."""
        from physics.kick import Kick, KickError
        from physics.realism.league import set_piece

        with self.state.lock:
            row, self.state.atlas_pick = self.state.atlas_pick, None
            base = self.state.scenario
            job = self.state.atlas
        if row is None:
            return
        if job is not None and isinstance(job.base, type(base)):
            base = base.replace(keeper=job.base.keeper)  # the atlas's keeper, not another
        try:
            s = set_piece(base, (row["x_m"], row["y_m"]))  # as the atlas set it
            kick = Kick.from_genes(row["kick"])
        except (ValueError, KeyError, TypeError, KickError) as exc:
            self.notify("Cannot take the kick from there", str(exc)[:200])
            return
        self._move_to(s, follow=False)
        flight = simulate(s, kick)
        with self.state.lock:
            self.state.best = flight
        self.view.show_atlas_kick(s, flight, row)
        self.state.show(flight)
        self.view.follow_ball()  # after the kick is shown: the sliders follow the ball
        self.do_robustness()

    def show_demo(self, item) -> None:
        """The demo's next item (app/gui/demo.py), for the worker: it alone solves."""
        with self.state.lock:
            self.demo_item = item
        self.signal("demo")

    def do_demo(self) -> None:
        """A famous kick reconstructed and shown, or a live solve streamed, as the
        demo asked; `demo_shown` is set once it is on screen."""
        from app.gui.demo import famous_note, reconstruct
        from physics.scenario import load
        from physics.setpiece import free_kick_from

        with self.state.lock:
            item, self.demo_item = self.demo_item, None
            busy = self.state.solving
        if item is None:
            return
        if busy:  # a screen's solve is queued: the demo's turn comes after it
            self.show_demo(item)
            return
        if item.kind == "restore":  # the demo stopped: the coach's situation again
            self._move_to(item.scenario, note="Demo stopped: back to your situation.")
            self.demo_shown.set()
            return
        base = load("default")
        if item.kind == "famous":
            self.cancel.clear()
            s, result = reconstruct(base, item.famous, cancel=self.cancel)
            self._move_to(s, best=result.flight, follow=False)
            self.view.show_result(s, result, [], "default",
                                  source=f"{item.famous.title} (reconstructed)")
            self.state.show(result.flight)
            note = famous_note(item.famous)
        else:
            s = free_kick_from(base, item.spot).replace(name="demo")
            self._move_to(s, follow=False)
            x, y = item.spot
            where = "central" if abs(y) < 1 else f"{abs(y):.0f} m {'right' if y > 0 else 'left'}"
            note = (f"**Demo: a live solve**, {x:.0f} m out, {where}: the solver finds the kick "
                    "over the wall and past the keeper while you watch.")
        self.view.say_demo(note)
        self.view.follow_ball()  # the sliders follow the ball
        if item.kind == "live":
            with self.state.lock:
                if self.state.solving:
                    self.show_demo(item)
                    return
                self.state.solving = True
            self.cancel.clear()
            self._demo_solve = True
            try:
                self.do_solve()
            finally:
                self._demo_solve = False
        self.demo_shown.set()

    def _move_to(self, s, *, best=None, note: str | None = None, follow: bool = True) -> None:
        """The one way the worker moves the situation (an atlas tap, the demo): the state
        takes the scenario and its wall (and a kick shown with it), the view draws it,
        says `note` in the demo's words, and the panels' sliders follow the ball."""
        with self.state.lock:
            self.state.set_scenario(s)
            self.state.wall_layout = WallLayout.from_scenario(s)
            if best is not None:
                self.state.best = best
        self.view.show_scenario(s)
        if note is not None:
            self.view.say_demo(note)
        if follow:
            self.view.follow_ball()

    def ended_without_result(self, no_result: bool, version: int) -> bool:
        """Wind up a solve that has nothing to show: cancelled, failed, or stale. A stale
        one (the target, wall or ball moved mid-solve) drops its kick and solves the new
        situation at once."""
        with self.state.lock:
            stale = self.state.version != version
        if not (no_result or stale):
            return False
        if stale:
            # Still solving, for the new situation: the card says so (never "Press
            # Solve" while a solve runs), the last flight stays as a ghost.
            self.view.clear_result()
            self.cancel.clear()
            self.signal("solve")  # state.solving stays set: no other screen's click in
            return True
        self.finish_solve()
        return True

    def finish_solve(self) -> None:
        """Panels first, then the flag: whoever sees `solving` false sees the panels idle."""
        self.view.set_solving(False)
        with self.state.lock:
            self.state.solving = False


    def do_calibrate_ball(self) -> None:
        """physics.coaching.ball_fit on the session; a fitted ball becomes the scenario's, for
        every screen, and the situation is solved again with it."""
        from physics.coaching.ball_fit import BallFitError, fit_ball

        with self._cond:
            client, self._ball_fit_client = self._ball_fit_client, None
        with self.state.lock:
            s = self.state.scenario
            kicks = list(self.state.measured)
        base = s.ball_type.name.split(" (calibrated")[0]
        seen = sum(k.observed is not None for k in kicks)
        try:
            fit = fit_ball(s, kicks, name=f"{base} (calibrated, {seen} kicks)")
        except BallFitError as exc:
            for listener in self.ball_listeners:
                listener(None, str(exc), client)
            return
        with self.state.lock:
            self.state.set_scenario(self.state.scenario.replace(ball_type=fit.ball))
        for listener in self.ball_listeners:
            listener(fit, None, client)
        self.resolve_soon()  # the kick for the club's own ball
        self.do_scenario()

def comparison_text(model: str, flight, other_model: str, other) -> str:
    """How the same kick ends under the other model (orange line)."""
    d = other.end_m - flight.end_m
    return (
        f"**{other_model}** model (orange): {other.outcome}, ends "
        f"{abs(d[1]):.2f} m further to the kicker's {'right' if d[1] > 0 else 'left'}, "
        f"{abs(d[2]):.2f} m {'higher' if d[2] > 0 else 'lower'} and "
        f"{abs(d[0]):.2f} m {'shorter' if d[0] > 0 else 'longer'} than with **{model}** "
        f"({flight.outcome}); flight {other.t_s:.2f} s against {flight.t_s:.2f} s."
    )
