"""The "Defend" panel: where the wall and the keeper should stand against a taker
(physics/coaching/defend.py, `freekick defend`). The coach picks the taker (the
squad's or a shipped profile) and the largest wall he will give, and presses
Defend; the search runs on the one worker (it calls the parallel kernels), streams
its progress here, and at the end the scene moves the wall and the keeper to the
recommended set-up and shows the taker's best kick against it, with the P(goal)
before and after on the card.

viser can hand a callback any value, so every one is checked here.
"""

from __future__ import annotations

import html
import threading
from collections.abc import Callable

import viser

from app.gui.state import AppState
from app.gui.worker import Worker
from physics.coaching import defend

SEARCHES = {"quick (about a minute)": "quick", "standard (about 2 minutes)": "standard"}
WALLS = [str(n) for n in range(defend.MAX_WALL_PLAYERS, -1, -1)]


def settings_for(search: str, max_wall: int) -> defend.Settings:
    """The panel's two budgets, as `freekick defend` and `--quick` run them."""
    if search == "quick":
        return defend.Settings(max_wall=max_wall, refine=1, finalists=2, wall_steps_m=(),
                               depth_steps_m=())
    return defend.Settings(max_wall=max_wall)


def before_after_words(report: defend.Report, taker: str) -> str:
    """The card's words: the trade, and the P(goal) before and after."""
    r, own = report.recommended, report.own
    if own.p_goal != own.p_goal:  # stopped before the own set-up was answered (NaN)
        return f"Defend against {taker}, stopped early: {report.sentence()}."
    before = f"{100 * own.p_goal:.0f} %"
    after = f"{100 * r.p_goal:.0f} %"
    if r.defence is None:
        return (f"Defend against {taker}: keep your set-up ({own.words}); his best kick "
                f"scores {before} against it, and no other set-up tried does better.")
    text = (f"Defend against {taker}: {report.sentence()}. Before: {own.words}, his best "
            f"kick scored {before}; now {after}")
    if r.p_goal > own.p_goal:  # the own set-up was better, but it uses more men than allowed
        text += (f", more than against your set-up, whose wall has more men than the "
                 f"{report.max_wall} you allow")
    return text + "."


class DefendPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, worker: Worker,
                 notify_client: Callable[[object, str, str], None],
                 players: Callable[[], dict]):
        """players: the takers to offer, by name (the Player picker's: shipped and squad)."""
        self.state = state
        self.worker = worker
        self.notify_client = notify_client
        self.players = players
        self.cancel = threading.Event()
        self.running = False
        gui = server.gui
        with gui.add_folder("Defend", expand_by_default=False):
            gui.add_markdown("Where your **wall** and **keeper** should stand against this "
                             "taker: every wall size and place is answered by his most "
                             "forgiving kick, and the set-up his best kick scores least "
                             "against wins.")
            names = list(players())
            self.taker = gui.add_dropdown("Taker", names or ["league"],
                                          initial_value="elite" if "elite" in names
                                          else (names or ["league"])[0])
            self.max_wall = gui.add_dropdown("Largest wall", WALLS, initial_value=WALLS[0])
            self.search = gui.add_dropdown("Search", list(SEARCHES),
                                           initial_value=list(SEARCHES)[1])
            self.button = gui.add_button("Defend", color="blue", icon=viser.Icon.SHIELD)
            self.stop = gui.add_button("Stop defending", disabled=True,
                                       icon=viser.Icon.PLAYER_STOP)
            self.progress = gui.add_progress_bar(0.0, animated=False)
            self.note = gui.add_markdown("")
        self.button.on_click(self.on_defend)
        self.stop.on_click(lambda event: self.cancel.set())
        self.taker.on_update(lambda event: None)  # its value is read when Defend is pressed

    def refresh_takers(self) -> None:
        """The squad's players, once the squad panel has added them to the picker."""
        names = list(self.players())
        if names and names != list(self.taker.options):
            value = self.taker.value
            self.taker.options = names
            self.taker.value = value if value in names else names[0]

    def on_defend(self, event) -> None:
        self.refresh_takers()
        name, wall, search = self.taker.value, self.max_wall.value, self.search.value
        takers = self.players()
        if not (isinstance(name, str) and name in takers and isinstance(wall, str)
                and wall in WALLS and isinstance(search, str) and search in SEARCHES):
            self.notify_client(event.client, "Not possible", "unknown Defend setting")
            return
        if self.running:
            self.notify_client(event.client, "Already defending",
                               "A defence is being searched; wait or press Stop defending.")
            return
        with self.state.lock:
            scenario = self.state.scenario
        try:
            settings = settings_for(SEARCHES[search], int(wall))
        except defend.DefendError as exc:
            self.notify_client(event.client, "Cannot defend", str(exc))
            return
        if scenario.ball_position_m[0] <= settings.wall_distance_m:
            self.notify_client(event.client, "Cannot defend",
                               "the ball is too close to the goal for a wall 9.15 m from it")
            return
        player = takers[name]
        self.running = True
        self.cancel.clear()
        self.button.disabled = True
        self.stop.disabled = False
        self.progress.value = 0.0
        self.note.content = f"Searching the defence against **{html.escape(name)}**..."
        self.worker.run_defend(lambda: self.job(scenario, player, settings))

    # ------------------------------------------------------------------ on the worker
    def job(self, scenario, player, settings: defend.Settings):
        """The search, on the worker's thread: returns (scenario, kick, words) to show,
        or None (stopped before any answer, or it failed)."""
        name = html.escape(player.name)

        def on_progress(p: defend.Progress) -> None:
            self.progress.value = 100.0 * p.done / max(p.total, 1)
            best = f" Best so far: {html.escape(p.best_words)}." if p.best_words else ""
            self.note.content = (f"Searching the defence against **{name}**: {p.done} of "
                                 f"about {p.total} set-ups answered.{best}")

        try:
            report = defend.search(scenario, player, settings, progress=on_progress,
                                   cancel=self.cancel)
        except defend.Cancelled:
            self.note.content = "Stopped before any set-up was answered."
            return None
        except (defend.DefendError, ValueError) as exc:
            self.note.content = f"Cannot defend: {html.escape(str(exc))}"
            return None
        finally:
            self.running = False
            self.button.disabled = False
            self.stop.disabled = True
        words = before_after_words(report, player.name)
        stopped = " (stopped early: the best of the set-ups answered so far)" \
            if report.cancelled else ""
        self.progress.value = 100.0
        sizes = "; ".join(f"{a.defence.wall_players or 'no wall'}"
                          f"{'-man' if a.defence.wall_players else ''}: "
                          f"{100 * a.p_goal:.0f} %" for a in report.by_wall_size)
        self.note.content = (f"**{html.escape(words)}**{stopped}\n\n"
                             f"His best kick against each wall size: {sizes}. "
                             f"{report.evaluations} set-ups answered in "
                             f"{report.seconds:.0f} s.")
        return report.scenario, report.recommended.kick, words
