"""The *Squad* panel and the recorder behind it: what the coach puts in (a kick by
hand, an uploaded session, a calibrated profile, a solved kick) is saved in the
squad database (physics/club/db.py) as it is accepted, one transaction each; the
panel picks a player, lists their sessions by date and plots their progress.

Callbacks run in viser's thread pool: the database serialises its own writes, and
the plot and P(goal) use only serial kernels (physics/club/history.py). The solved
kicks are saved when the worker says a solve has ended (`Worker.solved_listeners`),
in the worker's thread: the recorder reads the state and writes the database only."""

from __future__ import annotations

import base64
import html
import io
import threading
from collections.abc import Callable
from dataclasses import dataclass

import viser

from app.gui.state import AppState
from app.web.rate import CLICKS, RateLimit
from physics.club.db import ClubError, SquadDB
from physics.club.faults import REPLACED
from physics.club.history import Progress, progress, usual_kick_p_goal
from physics.coaching.export import kick_report
from physics.coaching.session import MeasuredKick, Session
from physics.player import PlayerProfile

NO_PLAYER = "(no player picked)"
MAX_LISTED = 12  # the last sessions listed; the plot shows them all
MAX_UNSAVED = 500  # changes kept in memory while the database cannot take them


@dataclass(frozen=True)
class Unsaved:
    what: str  # "the kick", "the session", ...: as the screen says it
    save: Callable[[], None]


def progress_png(rows: list[Progress], player: str) -> bytes:
    """Spread of speed, direction and spin, and P(goal), over the sessions."""
    import matplotlib

    matplotlib.use("Agg")  # no display: the server draws to memory
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.2, 4.2), dpi=90)
    axes = fig.subplots(2, 2, sharex=True).ravel()
    x = list(range(1, len(rows) + 1))
    series = (("speed spread (km/h)", [r.speed_sd_kmh for r in rows]),
              ("direction spread (deg)", [r.direction_sd_deg for r in rows]),
              ("spin spread (rpm)", [r.spin_sd_rpm for r in rows]),
              ("P(goal), usual kick (%)",
               [float("nan") if r.p_goal is None else r.p_goal * 100 for r in rows]))
    for ax, (title, ys) in zip(axes, series, strict=True):
        ax.plot(x, ys, "o-", color="#1f77b4" if "P(goal)" not in title else "#2ca02c")
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("session", fontsize=8)
    axes[3].set_ylim(-5, 105)
    fig.suptitle(f"{player}: {len(rows)} sessions", fontsize=10)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


class SquadPanel:
    def __init__(self, server: viser.ViserServer, state: AppState, controls, coaching,
                 squad: SquadDB | None, notify_client: Callable[[object, str, str], None],
                 join_url: str | None = None, worker=None):
        self.server = server
        self.state = state
        self.controls = controls
        self.db = squad
        self.notify_client = notify_client
        self.limit = RateLimit(**CLICKS)
        # (player, sitting) -> its open hand session; Clear session starts a new sitting
        self._hand_session: dict[tuple[str | None, int], int] = {}
        self._sitting = 0
        self._hand_lock = threading.Lock()
        self._unsaved: list[Unsaved] = []  # accepted changes the database has not taken
        self._save_lock = threading.Lock()  # one save at a time, oldest first
        self._refresh_lock = threading.RLock()
        self._stop = threading.Event()
        gui = server.gui
        if join_url is not None:
            from app.web.access import qr_svg

            with gui.add_folder("Join from a tablet", expand_by_default=False):
                gui.add_markdown(f"Scan, or open `{join_url}`")
                self.qr = gui.add_html(f'<div style="background:#fff;padding:8px;'
                                       f'text-align:center">{qr_svg(join_url)}</div>')
        if squad is None:
            return
        coaching.recorder = self
        controls.add_squad_players(squad.players())
        with gui.add_folder("Squad", expand_by_default=False):
            self.picker = gui.add_dropdown("Squad player", self.player_names(),
                                           hint="whose saved sessions to show")
            self.refresh_button = gui.add_button("Refresh")
            self.save_again = gui.add_button("Save again", hint="save the changes the "
                                             "database could not take (a full disk, a lock; "
                                             "a replaced file is opened again)")
            self.unsaved_note = gui.add_markdown("")
            self.listing = gui.add_markdown("")
            self.plot = gui.add_html("")
        self.picker.on_update(self.on_pick)
        self.refresh_button.on_click(self.on_refresh)
        self.save_again.on_click(self.on_save_again)
        if squad.read_only:
            self.unsaved_note.content = ("The squad database is read-only: it is shown here, "
                                         "and nothing new is saved in it.")
        self.refresh()
        if worker is not None:
            worker.solved_listeners.append(self.save_solve)

    # ------------------------------------------------------------------ the panel
    def player_names(self) -> list[str]:
        names = {p.name for p in self.db.players()} | set(self.db.session_players())
        return [NO_PLAYER, *sorted(names)]

    def on_pick(self, _event) -> None:
        if self.picker.value not in self.picker.options:  # the guard checks, and so do we
            return
        self.refresh(options=False)

    def on_refresh(self, event) -> None:
        if not self.limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        self.refresh()

    def refresh(self, options: bool = True, show: str | None = None) -> None:
        """Re-read the database: the picker's names, then the picked player's sessions.
        One refresh at a time (callbacks run in a pool), so the panel's handles have one
        writer; re-entrant, since picking a player runs on_pick in this thread."""
        with self._refresh_lock:
            self._refresh(options, show)

    def _refresh(self, options: bool, show: str | None) -> None:
        try:
            if options:
                names = self.player_names()
                if tuple(names) != tuple(self.picker.options):
                    self.picker.options = names
                if show is not None and show in names and self.picker.value != show:
                    self.picker.value = show  # its callback draws it
                    return
            name = self.picker.value
            records = self.db.sessions(None if name == NO_PLAYER else name)
        except ClubError as exc:
            self.listing.content = f"The squad database cannot be read: {html.escape(str(exc))}"
            return
        rows = progress(records)
        if not rows:
            self.listing.content = f"No saved sessions for {html.escape(str(name))}."
            self.plot.content = ""
            return
        lines = [f"**{len(rows)} saved sessions** (oldest first)"]
        if len(rows) > MAX_LISTED:
            lines.append(f"- (the last {MAX_LISTED})")
        for r in rows[-MAX_LISTED:]:
            pg = "" if r.p_goal is None else f", P(goal) {r.p_goal * 100:.0f} %"
            lines.append(f"- {r.started[:16].replace('T', ' ')}: {html.escape(r.source)}, "
                         f"{r.n_kicks} kicks; spread {r.speed_sd_kmh:.1f} km/h, "
                         f"{r.direction_sd_deg:.1f} deg, {r.spin_sd_rpm:.0f} rpm{pg}")
        self.listing.content = "\n".join(lines)
        png = base64.b64encode(progress_png(rows, name)).decode()
        self.plot.content = (f'<img alt="progress" style="width:100%" '
                             f'src="data:image/png;base64,{png}">')

    # ------------------------------------------------------------------ saving
    def _context(self) -> tuple[str | None, str, dict]:
        with self.state.lock:
            player = self.state.player.name if self.state.player is not None else None
            return player, self.state.scenario_name, self.state.scenario.to_json()

    def keep(self, what: str, save: Callable[[], None], client=None,
             quiet: bool = False) -> bool:
        """Queue one accepted change and save every waiting one, oldest first. A change
        the database cannot take now (a full disk, a lock, a read-only file) stays in
        memory, and the screen that made it is told in one line; the next change, or
        *Save again*, tries again. True when everything waiting is saved."""
        if self.db.read_only:
            self._say(client, quiet, f"Not saved: the squad database was opened read-only; "
                      f"{what} is on screen only (export it)")
            return False
        with self._save_lock:
            if len(self._unsaved) >= MAX_UNSAVED:
                self._say(client, quiet, f"Not saved: {MAX_UNSAVED} changes are already "
                          f"waiting for the database; {what} is on screen only (export it)")
                return False
            self._unsaved.append(Unsaved(what, save))
            waited = len(self._unsaved) - 1
            error, dropped = self._flush()
        for item, exc in dropped:  # refused for good: saying so is all that can be done
            self._say(client, quiet, f"Not saved: {item.what}: {exc}")
        if error is not None:
            self._say(client, quiet, f"Not saved: {error.reason}; {what} is kept on screen "
                      + ("(Squad > Save again opens the file now on disk and saves it there)"
                         if error.kind == REPLACED else
                         "and saved with the next change (or Squad > Save again)"))
        elif waited:
            self._say(client, quiet, f"Saved: {what} and the {waited} change(s) that were "
                      "waiting", title="Saved")
        self._show_unsaved(error)
        return error is None

    def _flush(self) -> tuple[ClubError | None, list]:
        """Save the waiting changes in order; stop at the first the database cannot
        take (it is kept); drop one refused for its own sake (it would never save)."""
        dropped = []
        while self._unsaved:
            item = self._unsaved[0]
            try:
                item.save()
            except ClubError as exc:
                if exc.kind is not None:
                    return exc, dropped
                dropped.append((item, exc))
            except (ValueError, TypeError) as exc:
                dropped.append((item, exc))
            self._unsaved.pop(0)
        return None, dropped

    def on_save_again(self, event) -> None:
        if not self.limit.allow(event.client_id):
            self.notify_client(event.client, "Too many clicks", "Wait a moment.")
            return
        with self._save_lock:
            n = len(self._unsaved)
            try:
                self._reopen_if_replaced()
            except ClubError as exc:
                self._say(event.client, False, f"Not saved: {exc}; {n} change(s) still kept "
                          "on screen")
                self._show_unsaved(exc)
                return
            error, dropped = self._flush()
        for item, exc in dropped:
            self._say(event.client, False, f"Not saved: {item.what}: {exc}")
        if error is not None:
            self._say(event.client, False, f"Not saved: {error.reason}; "
                      f"{len(self._unsaved)} change(s) still kept on screen")
        elif n:
            self._say(event.client, False, f"Saved the {n} change(s) that were waiting",
                      title="Saved")
        self._show_unsaved(error)
        if error is None and n:
            self.refresh()

    def _reopen_if_replaced(self) -> None:
        """*Save again* after the squad file was replaced (a backup restored over it)
        or deleted: open the file now at the path, and save what waits into it. The
        hand sessions are forgotten: their ids belong to the old file (in a restored
        one the same id may be another sitting), so the next kick starts its own."""
        if not self.db.replaced:
            return
        self.db.reopen()
        with self._hand_lock:
            self._hand_session.clear()
            self._sitting += 1
        print(f"freekick: the squad file {self.db.path} was replaced on disk; reopened it",
              flush=True)

    def _say(self, client, quiet: bool, line: str, title: str = "Not saved") -> None:
        if quiet:
            print(f"freekick: {line}", flush=True)
        else:  # the title says "Not saved"; the body is the rest of the line
            body = line.removeprefix(f"{title}: ")
            self.notify_client(client, title, body[:1].upper() + body[1:])

    def _show_unsaved(self, error: ClubError | None) -> None:
        n = len(self._unsaved)
        why = f" ({error.reason})" if error is not None else ""
        then = ("*Save again* opens the file now on disk and saves them there"
                if error is not None and error.kind == REPLACED else
                "saved with the next change or *Save again*")
        self.unsaved_note.content = "" if not n else (
            f"**{n} change(s) not saved yet**{why}: kept here, and {then}.")

    def kick_added(self, kick: MeasuredKick, client=None) -> None:
        player, name, scenario = self._context()
        key = (player, self._sitting)

        def save() -> None:
            with self._hand_lock:  # two screens adding at once share one hand session
                session_id = self.db.add_kick(self._hand_session.get(key), kick, player,
                                              name, scenario)
                self._hand_session[key] = session_id
            from physics.scenario import from_dict

            try:  # the sitting's usual kick changes with every kick: its P(goal) follows
                self.db.set_p_goal(session_id, usual_kick_p_goal(
                    from_dict(scenario), self.db.session_kicks(session_id)))
            except ClubError as exc:  # derived: the next kick's save puts it right
                print(f"freekick: P(goal) of the sitting not updated: {exc.reason}", flush=True)

        if self.keep("the kick", save, client):
            self.refresh(show=player or NO_PLAYER)

    def session_imported(self, filename: str, session: Session, client=None) -> None:
        player, name, scenario = self._context()
        from physics.scenario import from_dict

        p_goal = usual_kick_p_goal(from_dict(scenario), session.kicks)
        kicks, errors = list(session.kicks), list(session.errors)
        if self.keep("the session", lambda: self.db.save_session(
                player, filename or "upload", name, scenario, kicks, errors, p_goal), client):
            self.refresh(show=player or NO_PLAYER)

    def calibrated(self, profile: PlayerProfile, client=None) -> None:
        self.keep("the calibrated profile", lambda: self.db.save_player(profile), client)

    def cleared(self) -> None:
        with self._hand_lock:
            self._hand_session.clear()
            self._sitting += 1  # kicks still waiting keep the sitting they were added in

    def save_solve(self) -> None:
        """Save the solve that just ended (the worker calls this, with P(goal) done)."""
        with self.state.lock:
            best = self.state.best
            if best is None:
                return
            player = self.state.player
            # With no player picked the chance is the default taker's (the card's): not
            # a squad player's, so not saved as one.
            r = self.state.robustness if player is not None else None
            scenario = self.state.scenario
            objective = self.state.objective
            name = self.state.scenario_name
        try:
            report = kick_report(scenario, best, r, player, objective)
        except (ValueError, TypeError) as exc:
            print(f"freekick: a solved kick was not saved: {exc}", flush=True)
            return
        p_goal = None if r is None else float(r.p_goal)
        self.keep("the solved kick", lambda: self.db.save_solve(
            player.name if player else None, name, objective, report, p_goal), quiet=True)

    def stop(self) -> None:
        self._stop.set()
