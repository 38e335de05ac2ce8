"""What the app shows: the scene and the output panels (progress, convergence
plot, result). Written by the worker thread only, inside `server.atomic()`."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot

from app.gui import card as rc
from app.gui.framing import CARD_ABOVE_BAR_M
from app.gui.picture import strike_svg
from app.gui.scene import Scene, show_flight
from physics.coaching.report import kick_summary
from physics.coaching.session import summary
from physics.flight import Flight
from physics.scenario import Scenario
from physics.solvers import Progress, Result

CARD_LABEL = "/card"  # the card in the scene, above the crossbar
GHOST_LINE = "/flight/ghost"  # the last flight, while the moved situation re-solves
GHOST_COLOR = (150, 150, 150)
STREAM_CARD_PERIOD_S = 0.25  # the streaming card at 4 Hz: words, not an animation
MAX_DRAWN_KICKS = 250  # a session's kicks drawn (the rest summarised): see docs/app.md
DRAWN_POINTS = 30  # samples per drawn measured kick


@dataclass(kw_only=True)
class Panels:
    solve_button: viser.GuiButtonHandle
    stop_button: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    status: viser.GuiMarkdownHandle
    result: viser.GuiMarkdownHandle
    picture: viser.GuiHtmlHandle
    robustness: viser.GuiMarkdownHandle


def empty_plot() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (np.zeros(1), np.zeros(1), np.zeros(1))


def add_plot(server: viser.ViserServer) -> viser.GuiUplotHandle:
    """Best and population-mean cost against generation on a log scale, as in the
    paper's Fig. 8. The plot shows log10(Pi) on a linear axis: uPlot's own log
    axis labels small powers of ten as 0."""
    return server.gui.add_uplot(
        data=empty_plot(),
        series=(
            viser.uplot.Series(label="generation"),
            viser.uplot.Series(label="log10 best", stroke="#d32f2f", width=2),
            viser.uplot.Series(label="log10 mean", stroke="#388e3c", width=1),
        ),
        scales={"x": viser.uplot.Scale(time=False, auto=True),
                "y": viser.uplot.Scale(auto=True)},
        title="log10 cost Pi per generation",
        aspect=1.6,
    )


def history_arrays(history: list[tuple[int, float, float]]):
    if not history:
        return empty_plot()
    h = np.array(history, dtype=np.float64)
    # Pi can be 0 or inf (a generation of non-finite costs): clip to drawable values.
    best = np.log10(np.clip(h[:, 1], 1e-14, 1e6))
    mean = np.log10(np.clip(np.nan_to_num(h[:, 2], posinf=1e6), 1e-14, 1e6))
    return (h[:, 0], best, mean)


class View:
    def __init__(self, server: viser.ViserServer, scene: Scene, panels: Panels):
        self.server = server
        self.scene = scene
        self.panels = panels
        # Called with the result card's markdown whenever it changes (e.g. the player
        # view's own copy of the card). Called from the worker thread; a listener must
        # be quick and must not raise (an exception is printed and the others still run).
        self.card_listeners: list[Callable[[str], None]] = []
        self.card = ""
        self.card_state = ""  # "final", "best so far", "previous" or "" (no kick)
        self.solving = False
        self.pending = False  # a solve on release is due (the worker sets it)
        # The panels' places the view writes, handed over once by `connect` (the panels
        # are built after the view and the worker they talk to).
        self.situation_note: viser.GuiMarkdownHandle | None = None  # Target & wall, in words
        self.comparison_note: viser.GuiMarkdownHandle | None = None  # Air: the two models
        self.session_note: viser.GuiMarkdownHandle | None = None  # Measured kicks
        self.demo_note: viser.GuiMarkdownHandle | None = None  # Demo (the controls)
        self.plot: viser.GuiUplotHandle | None = None  # Advanced: the convergence plot
        self.atlas_panel = None  # app.gui.panels.atlas.AtlasPanel: its toggle and progress
        self._follow_ball: Callable[[], None] | None = None  # the sliders follow the ball
        self._scenario: Scenario | None = None
        self._card: rc.Card | None = None
        self._card_source = ""
        self._card_args: dict = {}
        self._last_stream_card = 0.0
        self.details: viser.GuiMarkdownHandle | None = None  # Advanced: the numbers
        self.whatif_note: viser.GuiMarkdownHandle | None = None  # What-if kick, in words
        self.ghost_flight: Flight | None = None
        self.last_flight: Flight | None = None  # the card's flight
        self.label = server.scene.add_label(
            CARD_LABEL, "", position=(0.0, 0.0, 3.2), anchor="bottom-center",
            font_screen_scale=0.9, visible=False)
        self.ghost = server.scene.add_line_segments(
            GHOST_LINE, np.zeros((1, 2, 3), np.float32), GHOST_COLOR, thickness=2.0,
            thickness_units="screen", visible=False)

    def connect(self, *, situation_note: viser.GuiMarkdownHandle,
                whatif_note: viser.GuiMarkdownHandle, details: viser.GuiMarkdownHandle,
                plot: viser.GuiUplotHandle, demo_note: viser.GuiMarkdownHandle,
                comparison_note: viser.GuiMarkdownHandle,
                session_note: viser.GuiMarkdownHandle, atlas_panel,
                follow_ball: Callable[[], None]) -> None:
        """The panels' places the worker's results go (app/gui/main.py, once, before the
        worker starts)."""
        self.situation_note = situation_note
        self.whatif_note = whatif_note
        self.details = details
        self.plot = plot
        self.demo_note = demo_note
        self.comparison_note = comparison_note
        self.session_note = session_note
        self.atlas_panel = atlas_panel
        self._follow_ball = follow_ball

    def follow_ball(self) -> None:
        """The panels' sliders follow a ball the worker moved (an atlas tap, the demo)."""
        if self._follow_ball is not None:
            self._follow_ball()

    def say_demo(self, text: str) -> None:
        if self.demo_note is not None:
            self.demo_note.content = text

    def atlas_shown(self) -> bool:
        """Whether the coach wants the atlas layer on the pitch."""
        return self.atlas_panel is None or self.atlas_panel.show.value is True

    def atlas_progress(self, job) -> None:
        if self.atlas_panel is not None:
            self.atlas_panel.progress(job)

    def _draw_history(self, data) -> None:
        if self.plot is not None:  # None only before `connect`
            self.plot.data = data

    def set_card(self, text: str) -> None:
        """The result card: the panel's result markdown, and every listener."""
        self.card = text
        self.panels.result.content = text
        for listener in list(self.card_listeners):
            try:
                listener(text)
            except Exception as exc:  # a listener must not stop the worker
                print(f"freekick: a card listener: {type(exc).__name__}: {exc}", flush=True)

    def render_card(self, state: str) -> None:
        """The card (panel, listeners, scene label) from the kept card and a state."""
        self.card_state = state if self._card is not None else ""
        if self._card is None:
            self.set_card(rc.idle_markdown(self.solving or self.pending))
            self.label.visible = False
            return
        self.set_card(rc.card_markdown(self._card, state, self._card_source))
        self.label.text = rc.card_label(self._card, state)
        self.label.visible = True

    def keep_card(self, s: Scenario, flight: Flight, source: str = "", **args) -> None:
        self._card_args = {"objective": "needle", **args}
        self._card = rc.card(s, flight, **self._card_args)
        self._card_source = source
        self.last_flight = flight
        self._scenario = s
        # Clear of the dots, and framed by every preset (app/gui/framing.py).
        self.label.position = (0.0, 0.0, s.goal_height_m + CARD_ABOVE_BAR_M)

    def show_scenario(self, s: Scenario) -> None:
        """A new situation: the last flight stays as a grey ghost until a new one comes
        (a solve on release is on its way, or the coach presses Solve)."""
        ghost = self.last_flight if self.last_flight is not None else self.ghost_flight
        with self.server.atomic():
            if self.situation_note is not None:  # the signed sliders, said in words
                self.situation_note.content = rc.aim_point_words(s)
            self.scene.set_scenario(s)
            self.scene.show_best(None)
            self.show_ghost(ghost)
        self.clear_result()

    def show_ghost(self, flight: Flight | None) -> None:
        self.ghost_flight = flight
        show_flight(self.ghost, flight)

    def show_comparison(self, flight: Flight | None, text: str) -> None:
        note = self.comparison_note
        with self.server.atomic():
            self.scene.show_compare(flight)
            if note is not None:
                note.content = text

    def show_manual(self, flight: Flight | None, s: Scenario | None = None) -> None:
        """The what-if kick (blue line), and its outcome live in the card's words."""
        with self.server.atomic():
            self.scene.show_manual(flight)
            if self.whatif_note is not None:
                self.whatif_note.content = (
                    "" if flight is None or s is None else rc.whatif_markdown(s, flight))

    def set_solving(self, solving: bool) -> None:
        with self.server.atomic():
            self.solving = solving
            self.panels.solve_button.disabled = solving
            self.panels.stop_button.disabled = not solving
            if solving:
                self.panels.progress.value = 0.0
                self.panels.status.content = "Solving..."
                # The old result is not for this solve: greyed, said so; its strike
                # picture goes until the new kick's.
                self.render_card("previous")
                self.panels.picture.visible = False
            elif self.card_state == "previous":
                # Ended with nothing new (stopped, failed) on the same situation: the
                # old result still answers it (a moved situation cleared it first).
                self.render_card("final")
                self.panels.picture.visible = True
            elif self.card_state == "best so far":
                # Stopped before an answer (a forgiving solve has none until its end).
                self._card = None
                self.render_card("")
            elif self._card is None:
                self.render_card("")

    def show_progress(self, p: Progress, history, s: Scenario | None = None) -> None:
        with self.server.atomic():
            self.scene.show_best(p.trajectory)
            if p.trajectory is not None:
                self.show_ghost(None)  # the new flight has arrived
            self.panels.progress.value = 100.0 * p.fraction
            self._draw_history(history_arrays(history))
            if p.stage == "forgiving":
                self.panels.status.content = (
                    f"Looking for the kick that scores most often: "
                    f"{100 * (p.best_score or 0.0):.0f} % of the player's tries score so far")
            else:
                self.panels.status.content = (
                    f"Solving: best so far {p.best_outcome}" + (
                        " (then the kick that scores most often)"
                        if p.objective == "forgiving" else ""))
            if self.details is not None:
                self.details.content = (f"- generation {p.generation}, {p.evaluations} kicks "
                                        f"flown, best cost Pi {p.best_cost:.3g}")
            now = time.perf_counter()
            if s is not None and p.trajectory is not None \
                    and now - self._last_stream_card >= STREAM_CARD_PERIOD_S:
                self._last_stream_card = now
                self.keep_card(s, p.trajectory, "")
                self.render_card("best so far")

    def show_result(self, s: Scenario, result: Result, history, method: str = "",
                    source: str | None = None) -> None:
        """source: what the card's title says the kick is (default: the solve's)."""
        summary = kick_summary(s, result.flight)
        strike = summary["strike"]
        forgiving = result.objective == "forgiving"
        with self.server.atomic():
            self.scene.show_best(result.flight)
            self.show_ghost(None)
            self.panels.progress.value = 100.0
            self._draw_history(history_arrays(history))
            kind = "the kick that scores most often" if forgiving else "the kick"
            if "cancelled" in result.stop_reasons:
                head = "Stopped: the best kick found before Stop."
            else:
                took = (f"{result.seconds:.1f} s" if result.seconds >= 0.1
                        else "under a tenth of a second")
                head = f"Done: {kind}, found in {took}."
            self.panels.status.content = head + (
                "" if result.scored else " No scoring kick found: the closest one is shown.")
            if source is None:
                source = "Most forgiving kick" if forgiving else ""
            self.keep_card(s, result.flight, source, objective=result.objective)
            self.render_card("final")
            if self.details is not None:
                self.details.content = rc.advanced_markdown(summary, result, method)
            self.panels.picture.content = strike_svg(
                strike["left_cm"] / 100, strike["up_cm"] / 100, s.ball_radius_m)
            self.panels.picture.visible = True

    def say_status(self, text: str) -> None:
        """The line under Solve (the warm-up's progress, Ready)."""
        self.panels.status.content = text

    def show_robustness(self, r, needle, player, default: bool = False) -> None:
        """P(goal) under the player's scatter (on the card), how the misses go, and the
        crossing cloud on the goal mouth. default: `player` is the default taker (none
        is picked), and the card says so."""
        with self.server.atomic():
            if r is None:
                self.scene.show_robustness(None, None, None)
                self.panels.robustness.content = (
                    "Pick a **player** (Ball & scenario) to see the chance of scoring."
                    if player is None else "")
                return
            lo, hi = r.ci95
            s = r.shares
            share = {k: round(100 * v) for k, v in s.items()}
            who = (f"a {rc.escape(player.name)} taker (no player picked: Ball & scenario > "
                   "Player)" if default else rc.escape(player.name))
            lines = [
                f"**Out of 100 tries like this by {who}: {share['goal']} "
                f"score**, {share['saved']} saved by the keeper, {share['wall']} hit the wall, "
                f"{share['over']} go over, {share['wide']} go wide, {share['frame']} hit the "
                f"woodwork, {share['short']} fall short.",
                "- Dots on the goal line: where the tries cross it (green goal, cyan saved, "
                "orange over, purple wide, white woodwork).",
            ]
            if r.ellipse is not None:
                e = r.ellipse
                lines.append(f"- 95 of 100 cross inside the ring, {2 * e.semi_axes_m[0]:.1f} m "
                             f"across and {2 * e.semi_axes_m[1]:.1f} m high.")
            if needle is not None:
                lines.append(f"- The kick that hits your spot exactly scores "
                             f"{100 * needle.p_goal:.0f} of 100.")
            self.panels.robustness.content = "\n".join(lines)
            if self.details is not None:
                extra = (f"\n- P(goal) {100 * r.p_goal:.1f} % (95 % interval {100 * lo:.1f}-"
                         f"{100 * hi:.1f} %) over {r.n} simulated tries")
                if extra not in self.details.content:
                    self.details.content += extra
            if self._card is not None and self.card_state == "final":
                self.keep_card(self._scenario, self.last_flight, self._card_source,
                               **{**self._card_args, "robustness": r, "needle": needle,
                                  "player": player, "default_player": default})
                self.render_card("final")
            outline = r.ellipse.outline() if r.ellipse is not None else None
            self.scene.show_robustness(r.crossings_m, r.crossing_categories, outline)

    def show_session(self, flown, errors, advice: str = "") -> None:
        """advice: the best kick of any kind, when it scores more than his own kind's."""
        note = self.session_note
        drawn = flown[-MAX_DRAWN_KICKS:]
        with self.server.atomic():
            self.scene.show_session([thin_flight(f.flight) for f in drawn])
            if note is None:
                return
            if not flown and not errors:
                note.content = "No measured kicks yet."
                return
            goals = sum(f.flight.scored for f in flown)
            lines = [f"**{len(flown)} measured kicks, {goals} goals** (green lines score, "
                     "red miss)"]
            if len(flown) > len(drawn):
                lines.append(f"- the last {len(drawn)} are drawn; all {len(flown):,} are in "
                             "the goals, the spread and the exports")
            for f in flown[-6:]:
                said = "**goal**" if f.flight.scored else f.flight.outcome
                lines.append(f"- {rc.escape(f.kick.label)}: {said}, "
                             f"{f.flight.miss_m * 100:.0f} cm from the target. To his "
                             f"optimum (his kind of kick): {rc.correction_words(f.correction)}")
            if len(flown) > 6:
                lines.insert(1, f"- (the last 6 of {len(flown)})")
            stats = summary([f.kick for f in flown])
            if advice:
                lines.append(f"- {advice}")
            if len(flown) >= 2:
                lines.append("- the session on average: " + rc.session_words(stats))
            for line, message in errors[:5]:
                lines.append(f"- line {line} skipped: {rc.escape(message)}")
            if len(errors) > 5:
                lines.append(f"- and {len(errors) - 5} more bad lines")
            note.content = "\n".join(lines)

    def show_atlas(self, rows: list[dict] | None, spacing_m: float) -> None:
        with self.server.atomic():
            self.scene.show_atlas(rows, spacing_m)

    def show_atlas_kick(self, s: Scenario, flight: Flight, row: dict) -> None:
        """The kick of a tapped atlas spot, in the result panel."""
        side = "left" if row["y_m"] < 0 else "right"
        self._show_kick(s, flight,
                        f"Atlas spot {row['x_m']:.0f} m out, {abs(row['y_m']):.0f} m {side}: "
                        f"P(goal) {100 * row['p_goal']:.0f} % with its most forgiving kick",
                        "From the atlas")

    def show_defence_kick(self, s: Scenario, flight: Flight, words: str) -> None:
        """The taker's best kick against the defence the Defend panel set, on the card
        with the P(goal) before and after in words."""
        self._show_kick(s, flight, words, words)

    def _show_kick(self, s: Scenario, flight: Flight, status: str, label: str) -> None:
        """A kick shown as the result (the atlas's or the defence's): the scene, the
        status line, the card, the Advanced numbers and the picture of the strike."""
        summary = kick_summary(s, flight)
        strike = summary["strike"]
        with self.server.atomic():
            self.scene.show_best(flight)
            self.show_ghost(None)
            self.panels.status.content = status
            self.keep_card(s, flight, label)
            self.render_card("final")
            if self.details is not None:
                self.details.content = rc.advanced_markdown(summary)
            self.panels.picture.content = strike_svg(
                strike["left_cm"] / 100, strike["up_cm"] / 100, s.ball_radius_m)
            self.panels.picture.visible = True

    def clear_result(self) -> None:
        """No result for this situation: while a solve runs (a re-solve of a moved
        situation) the card says so, never "Press Solve"."""
        with self.server.atomic():
            self.scene.show_best(None)
            if self.last_flight is not None:
                self.show_ghost(self.last_flight)  # until the new flight arrives
            self.panels.progress.value = 0.0
            self._draw_history(empty_plot())
            self._card = None
            self.last_flight = None
            self.render_card("")
            self.label.visible = False
            self.panels.picture.visible = False
            self.panels.status.content = ""
            self.panels.robustness.content = ""
            if self.details is not None:
                self.details.content = ""
            self.scene.show_robustness(None, None, None)


def thin_flight(flight: Flight, points: int | None = None) -> Flight:
    """A measured kick as drawn: about `points` samples (first and last kept), so a
    full session stays small for every screen (viser sends each node to each)."""
    points = DRAWN_POINTS if points is None else points
    n = len(flight.positions_m)
    if n <= points:
        return flight
    keep = np.unique(np.linspace(0, n - 1, points).round().astype(int))
    return dataclasses.replace(flight, positions_m=flight.positions_m[keep],
                               times_s=flight.times_s[keep])
