"""Assembles the app on a viser server: state, scene, panels, controls, the
solver worker and the animator."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser

from app.gui import opening
from app.gui.animator import Animator
from app.gui.framing import DEFAULT_PRESET, PRESETS, Framing, camera_pose
from app.gui.panels.air import AirPanel
from app.gui.panels.atlas import AtlasPanel
from app.gui.panels.coaching import CoachingPanel
from app.gui.panels.controls import ControlPanel
from app.gui.panels.defend import DefendPanel
from app.gui.panels.keeper import KeeperPanel
from app.gui.player_view import PlayerViews
from app.gui.scene import Scene
from app.gui.state import AppState, WallLayout
from app.gui.view import Panels, View
from app.gui.worker import Worker
from app.web import viser_internals as vi
from app.web.guard import GuiGuard
from app.web.rate import SOLVE, RateLimit
from app.web.roles import Roles
from physics.player import load_player
from physics.scenario import load
from physics.solvers import Result

# The start-up solve takes 1-3 s once the kernels are compiled; past this the app
# serves anyway and the solve lands when it lands.
START_SOLVE_WAIT_S = 120.0


@dataclass(kw_only=True)
class App:
    """The running app, built whole by `build_app`: every part by name."""

    server: viser.ViserServer
    state: AppState
    scene: Scene
    view: View
    panels: Panels
    controls: ControlPanel
    air: AirPanel
    coaching: CoachingPanel
    worker: Worker
    animator: Animator
    guard: GuiGuard  # what clients send, checked before viser applies it
    solve_limit: RateLimit  # Solve presses per screen
    keeper: KeeperPanel  # Keeper & wall
    atlas_panel: AtlasPanel  # Atlas
    defend: DefendPanel  # Defend: the wall and the keeper against a taker
    squad: object | None  # app.gui.panels.squad.SquadPanel, None without a database
    framing: Framing  # camera presets and the panel's place, per screen
    roles: Roles  # the player view and the coach's lock, enforced here
    player_views: PlayerViews  # each screen's own controls

    def notify_all(self, title: str, body: str) -> None:
        for client in self.server.get_clients().values():
            client.add_notification(title, body, auto_close_seconds=6.0, color="red")

    def stop(self) -> None:
        self.worker.stop()
        self.animator.stop()
        self.coaching.video.stop()  # the uploaded clip's folder
        if self.squad is not None:
            self.squad.stop()


def build_app(server: viser.ViserServer, scenario_name: str = "default",
              scenarios_dir: Path | None = Path("scenarios"), start: bool = True,
              squad=None, join_url: str | None = None, solve_at_start: bool = True,
              wait: bool = True, warm_in_child: bool = False) -> App:
    """squad: a physics.club.db.SquadDB the app saves into (none: nothing is kept);
    join_url: the address with the access code, shown as a QR code; solve_at_start:
    solve the opening situation once warmed up (with start), so that the first screen
    opens on a solved kick and its card, not on an empty scene.

    The opening situation's solved kick (shipped, or cached by the last run:
    app/gui/opening.py) is drawn at once, before any kernel is ready. wait: return once
    the kernels are ready and the opening solve is done (the tests); `freekick serve`
    returns at once, with the kernels compiling in a child process (warm_in_child)."""
    scenario = load(scenario_name)
    state = AppState(scenario=scenario, scenario_name=scenario.name,
                     wall_layout=WallLayout.from_scenario(scenario),
                     wall_thickness_m=scenario.wall.thickness_m if scenario.wall else 0.4,
                     generations=scenario.ga.generations,
                     default_taker=load_player(opening.DEFAULT_TAKER))
    server.gui.configure_theme(control_width="large", show_share_button=False)
    scene = Scene.build(server, scenario)
    gui = server.gui
    with gui.add_folder("Solve"):
        solve_button = gui.add_button("Solve", color="green", icon=viser.Icon.TARGET)
        stop_button = gui.add_button("Stop", disabled=True, icon=viser.Icon.PLAYER_STOP)
        progress = gui.add_progress_bar(0.0, animated=False)
        status = gui.add_markdown("Warming up the solver...")
        result = gui.add_markdown("Press **Solve** to find the kick.")
        picture = gui.add_html("", visible=False)
        robustness = gui.add_markdown("")
    panels = Panels(solve_button=solve_button, stop_button=stop_button, progress=progress,
                    status=status, result=result, picture=picture, robustness=robustness)
    view = View(server, scene, panels)

    def notify(title: str, body: str) -> None:  # every screen (App.notify_all's words)
        for client in server.get_clients().values():
            client.add_notification(title, body, auto_close_seconds=6.0, color="red")

    worker = Worker(state, view, notify)

    def notify_client(client, title: str, body: str) -> None:
        live = server.get_clients()
        targets = [client] if client is not None else list(live.values())
        for c in targets:
            if c.client_id not in live:  # gone (a long video job outlived its screen):
                continue  # viser would warn, with a source line, in the server's log
            c.add_notification(title, body, auto_close_seconds=6.0, color="red")

    framing = Framing(server, state, scene)  # every screen's camera, framed for its canvas
    set_camera = framing.set_preset
    show_scenario = view.show_scenario

    def show_and_frame(s) -> None:  # the worker redrew the scene: re-frame the screens
        show_scenario(s)
        framing.on_scenario(s)

    view.show_scenario = show_and_frame

    guard = GuiGuard(server, notify_client)  # first, so no value reaches a callback unchecked
    controls = ControlPanel(server, state, worker, notify_client, scenarios_dir, set_camera)
    air = AirPanel(server, state, worker, notify_client)
    controls.listeners.append(air.sync)  # a picked scenario brings its own air
    coaching = CoachingPanel(server, state, worker, controls, notify_client)
    keeper = KeeperPanel(server, state, worker, notify_client)
    controls.listeners.append(keeper.sync)  # a picked scenario brings its own keeper and wall
    atlas_panel = AtlasPanel(server, state, worker, notify_client, lambda: controls.players)
    defend_panel = DefendPanel(server, state, worker, notify_client, lambda: controls.players)

    def after_move() -> None:  # the worker moved the ball (an atlas tap)
        controls.sync_from_scenario()
        for sync in controls.listeners:
            sync()

    view.connect(situation_note=controls.c.where, whatif_note=controls.c.whatif_note,
                 details=controls.c.details, plot=controls.c.plot,
                 demo_note=controls.demo_note,
                 comparison_note=air.c.comparison, session_note=coaching.c.note,
                 atlas_panel=atlas_panel, follow_ball=after_move)
    animator = Animator(state, scene)
    animator.kernels = worker.ready  # the keeper's judgement is a kernel: not before
    animator.on_frame.append(framing.follow)  # the follow camera rides with the ball
    animator.note = keeper.c.shot
    squad_panel = None
    if squad is not None or join_url is not None:
        from app.gui.panels.squad import SquadPanel

        squad_panel = SquadPanel(server, state, controls, coaching, squad, notify_client,
                                 join_url, worker)
        atlas_panel.refresh_players()  # the squad's profiles, now in the Player picker

    solve_limit = RateLimit(**SOLVE)

    def on_solve(event) -> None:
        if not solve_limit.allow(event.client_id):
            notify_client(event.client, "Too many solves",
                          "This screen asked for several solves in a few seconds; wait a moment.")
        elif not worker.ready.is_set():
            # Queued: the worker solves once its kernels are ready, and says so meanwhile.
            if worker.request_solve():
                worker.say_warming(time.monotonic() - worker.warm_started)
            else:
                notify_client(event.client, "Solve queued",
                              "The solver is getting ready; the solve starts then.")
        elif not worker.request_solve():
            notify_client(event.client, "Already solving",
                          "A solve is running (perhaps from another screen); wait or press Stop.")

    solve_button.on_click(on_solve)
    stop_button.on_click(lambda event: worker.request_cancel())
    scene.target_drag.on_update(lambda handle: controls.on_target_drag(handle))

    position, look_at = camera_pose(DEFAULT_PRESET, scenario)
    server.initial_camera.position = position
    server.initial_camera.look_at = look_at
    server.initial_camera.up = (0.0, 0.0, 1.0)

    # What a screen in the player view, or any but the coach's while he has locked the
    # situation, may still use; everything else it sends is dropped (app/gui/player_view.py).
    roles = Roles(server, notify_client)
    # (Measured kicks' inputs and Add, and the exports; not Clear session nor Calibrate,
    # which change the coach's session and player. A typed number is its text field.)
    kicks = [h for name, h in vars(coaching.c).items() if name not in ("clear", "calibrate")]
    free = [controls.c.play, controls.c.slow, *(getattr(h, "text", h) for h in kicks)]
    free += [h for h in vi.input_handles(server)
             if isinstance(h, viser.GuiButtonHandle) and h.label in PRESETS]
    roles.free = {u for u in map(vi.uuid_of, free) if u is not None}
    # After every panel: the roles wrap the handlers they registered, the guard's too.
    vi.install_filters(server, guard, roles)
    player_views = PlayerViews(server, state, roles, view, framing, worker, coaching)
    app = App(server=server, state=state, scene=scene, view=view, panels=panels,
              controls=controls, air=air, coaching=coaching, worker=worker, animator=animator,
              guard=guard, solve_limit=solve_limit, keeper=keeper, atlas_panel=atlas_panel,
              defend=defend_panel,
              squad=squad_panel, framing=framing, roles=roles, player_views=player_views)

    @server.on_client_connect
    def _(client: viser.ClientHandle) -> None:
        framing.attach(client)
        player_views.attach(client)

    @server.on_client_disconnect
    def _(client: viser.ClientHandle) -> None:
        solve_limit.forget(client.client_id)
        framing.detach(client)
        player_views.detach(client)
        # The last screen has gone: nobody is waiting for the solve's result.
        if not server.get_clients():
            worker.request_cancel()

    shown = show_opening(state, view, worker, scenario_name)
    if start:
        worker.warm_in_child = warm_in_child
        worker.start()
        animator.start()
        if shown:
            worker.signal("opening")  # flown again once the kernels are ready
        else:
            worker.opened.set()
            if solve_at_start:
                worker.request_solve()  # queued behind the warm-up; streams in then
        if wait:
            worker.ready.wait()
            # The drawn kick checked (its chance measured again): nothing of the start
            # is still being written when the caller (a test) looks.
            worker.opened.wait(START_SOLVE_WAIT_S)
            deadline = time.monotonic() + START_SOLVE_WAIT_S
            while time.monotonic() < deadline:
                with state.lock:
                    if not state.solving:
                        break
                time.sleep(0.05)
    return app


def show_opening(state: AppState, view: View, worker: Worker, scenario_name: str) -> bool:
    """Draw the opening situation's solved kick from its record (no kernel needed),
    with the default taker's chance; whether there was one for this situation."""
    s = state.scenario
    taker = state.default_taker
    worker.opening_key = opening.situation_key(s, taker, state.generations)
    worker.opening_version = state.version
    found = opening.find(s, scenario_name, taker, state.generations)
    if found is None:
        return False
    f = found.flight
    result = Result(kick=f.kick, cost=f.cost, outcome=f.outcome, flight=f,
                    evaluations=found.evaluations, generations=found.generations,
                    seconds=found.seconds, stop_reasons={}, history_best=np.zeros(0),
                    history_mean=np.zeros(0))
    with state.lock:
        state.best = f
        state.robustness = found.robustness
    worker.opening = found
    view.show_result(s, result, [], opening.METHOD)
    view.say_status("The solved kick for this situation" + (
        " (shipped with freekick)." if found.source == "shipped" else " (from the last run)."))
    if found.robustness is not None:
        view.show_robustness(found.robustness, None, taker, default=True)
    state.show(f)
    return True
