"""The app in-process, on a real ViserServer: GUI handles and callbacks, solves
through the worker (streamed, refused twice, cancelled, restarted on a change),
the what-if kick, bad GUI values, and two raw websocket clients."""

import json
import threading
import time

import numpy as np
import pytest
import viser
from viser_clients import connect_clients, wait_for

from app.cli.serve import PortTakenError, check_port
from app.gui.main import build_app


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    yield a
    a.stop()
    server.stop()


def reset(app, method="default"):
    wait_for(lambda: not app.state.solving, what="idle worker")
    app.controls.c.method.value = method
    app.controls.c.seed.value = 0


def solve_and_wait(app):
    assert app.worker.request_solve()
    wait_for(lambda: not app.state.solving, what="solve to finish")


def test_solve_streams_and_fills_the_result_panel(app):
    reset(app)
    before = app.worker.publishes
    solve_and_wait(app)
    assert app.worker.publishes > before  # at least one streamed best-so-far
    card = app.panels.result.content
    assert card.startswith("### GOAL, ")  # and where: "GOAL, top-left corner"
    assert "km/h" in card and "**Strike**" in card and "cost" not in card
    assert app.view.card == card and app.view.label.visible  # the scene's copy too
    assert "miss" in app.view.details.content and "cost Pi" in app.view.details.content
    assert app.panels.picture.visible and "<svg" in app.panels.picture.content
    # The flight drawn ends on the target.
    pts = app.scene.best_line.points
    assert len(pts) > 10
    assert np.linalg.norm(pts[-1, 1] - np.array(app.state.scenario.target_m)) < 1e-3
    x, best, mean = app.view.plot.data
    assert len(x) == len(app.state.history) and np.all(best <= mean + 1e-9)  # log10 Pi
    assert not app.panels.solve_button.disabled and app.panels.stop_button.disabled
    # The solved kick is what the ball replays.
    assert app.state.display is app.state.best


def test_a_second_click_while_solving_is_refused(app):
    reset(app, "paper")
    assert app.worker.request_solve()
    assert not app.worker.request_solve()  # a second device's click
    wait_for(lambda: app.panels.solve_button.disabled or not app.state.solving)
    wait_for(lambda: not app.state.solving)


def test_stop_cancels_within_a_generation(app):
    reset(app, "paper")
    app.controls.c.generations.value = 100000  # long enough to need Stop
    try:
        assert app.worker.request_solve()
        wait_for(lambda: len(app.state.history) >= 3, what="a few generations")
        app.panels.stop_button.value = True  # fires on_click with event.client None
        wait_for(lambda: not app.state.solving, timeout=10, what="the cancel")
        assert app.worker.last_result is None or app.worker.last_result.generations < 100000
    finally:
        app.controls.c.generations.value = 500


def test_moving_the_target_mid_solve_resolves_for_the_new_target(app):
    reset(app, "paper")
    c = app.controls.c
    assert app.worker.request_solve()
    wait_for(lambda: len(app.state.history) >= 2, what="the solve to start")
    c.target_y.value = 2.5  # the far corner, during the solve
    c.target_z.value = 1.5
    wait_for(lambda: app.state.best is not None and not app.state.solving, timeout=60,
             what="the re-solve")
    assert app.state.scenario.target_m == (0.0, 2.5, 1.5)
    np.testing.assert_allclose(app.scene.target.position, (0.0, 2.5, 1.5))
    end = app.state.best.end_m
    assert np.linalg.norm(end - np.array([0.0, 2.5, 1.5])) < 0.5


def test_wall_controls_move_the_wall_and_bad_values_are_refused(app):
    reset(app)
    c = app.controls.c
    c.wall_distance.value = 12.0
    wait_for(lambda: np.linalg.norm(np.array(app.scene.wall.position[:2])
                                    - np.array(app.state.scenario.wall.center_xy)) < 1e-6)
    bx, by, _ = app.state.scenario.ball_position_m
    cx, cy = app.state.scenario.wall.center_xy
    to_goal = -np.array([bx, by]) / np.hypot(bx, by)
    # The slider is the distance along the line from the ball to the goal.
    assert np.dot([cx - bx, cy - by], to_goal) == pytest.approx(12.0, abs=1e-9)
    before = app.state.scenario
    c.ball_x.value = 8.0  # the ball 8 m out with the wall 12 m from it: behind the line
    assert app.state.scenario == before  # refused, nothing lost
    assert c.ball_x.value == pytest.approx(before.ball_position_m[0])  # the slider goes back
    c.ball_x.value = 22.0
    c.wall_on.value = False
    wait_for(lambda: not app.scene.wall.visible)
    assert app.state.scenario.wall is None
    c.wall_on.value = True
    c.wall_distance.value = 9.15
    wait_for(lambda: app.scene.wall.visible)


def test_what_if_kick_flies_live(app):
    reset(app)
    c = app.controls.c
    c.whatif_on.value = True
    wait_for(lambda: app.scene.manual_line.visible, what="the what-if flight")
    first = app.scene.manual_line.points.copy()
    c.spin.value = 1200.0
    wait_for(lambda: not np.array_equal(app.scene.manual_line.points, first))
    c.whatif_on.value = False
    wait_for(lambda: not app.scene.manual_line.visible)


def test_the_ball_animates_and_pauses(app):
    reset(app)
    solve_and_wait(app)
    p0 = np.array(app.scene.ball.position)
    wait_for(lambda: np.linalg.norm(np.array(app.scene.ball.position) - p0) > 0.1,
             what="the ball to move")
    app.controls.c.play.value = True  # pause
    assert not app.state.playing
    time.sleep(0.1)
    p1 = np.array(app.scene.ball.position)
    time.sleep(0.2)
    np.testing.assert_allclose(app.scene.ball.position, p1)
    app.controls.c.play.value = True
    assert app.state.playing


def test_scenario_picker_loads_the_paper_scenario(app):
    reset(app)
    app.controls.c.scenario.value = "paper"
    wait_for(lambda: app.state.scenario.name == "paper")
    wait_for(lambda: tuple(app.scene.target.position) == (0.0, -3.0, 2.3))
    assert app.controls.c.target_y.value == pytest.approx(-3.0)
    app.controls.c.scenario.value = "default"
    wait_for(lambda: app.state.scenario.name == "default")


def test_two_clients_share_a_solve_and_one_may_leave(app):
    reset(app, "paper")
    port = app.server.get_port()
    stop = threading.Event()
    sockets = connect_clients(port, 2, stop)
    wait_for(lambda: len(app.server.get_clients()) == 2, what="two clients")
    assert app.worker.request_solve()
    wait_for(lambda: len(app.state.history) >= 2)
    sockets[0].close()  # the tablet leaves mid-solve
    wait_for(lambda: not app.state.solving)
    assert app.panels.result.content.startswith("###")
    stop.set()
    sockets[1].close()


def test_a_taken_port_is_reported():
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        with pytest.raises(PortTakenError, match=f"port {port}"):
            check_port("127.0.0.1", port)


def test_dragging_the_target_is_clamped_to_the_mouth(app):
    reset(app)

    class Dragged:  # what viser's transform-controls callback hands over
        position = (0.4, -9.0, 1.234)

    app.controls.on_target_drag(Dragged())
    s = app.state.scenario
    wait_for(lambda: app.state.scenario.target_m[1] == -s.goal_width_m / 2)
    assert app.state.scenario.target_m == (0.0, -s.goal_width_m / 2, 1.23)
    wait_for(lambda: np.allclose(app.scene.target.position, app.state.scenario.target_m),
             what="the worker to move the target")
    app.controls.c.target_y.value = -2.9
    app.controls.c.target_z.value = 2.0


def test_the_coach_switches_models_and_match_conditions(app):
    reset(app)
    a = app.air.c
    assert app.state.scenario.aero == "measured" and a.model.value == "measured"
    sea_density = app.state.scenario.air_density_kg_m3
    # A venue preset moves the altitude, and the air thins.
    a.venue.value = "La Paz, Estadio Hernando Siles (3,637 m)"
    wait_for(lambda: app.state.scenario.conditions is not None
             and app.state.scenario.conditions.altitude_m == 3637.0, what="La Paz's air")
    s = app.state.scenario
    assert s.air_density_kg_m3 < 0.7 * sea_density
    assert "kg/m^3" in a.air.content and "drag crisis" in a.air.content
    # The same what-if kick flies further in thin air, and differently with the paper's model.
    c = app.controls.c
    c.whatif_on.value = True
    wait_for(lambda: app.scene.manual_line.visible and app.state.display is not None)
    a.compare.value = True
    wait_for(lambda: app.scene.compare_line.visible, what="the other model's flight")
    assert "paper" in a.comparison.content and "orange" in a.comparison.content
    measured_pts = app.scene.manual_line.points.copy()
    assert not np.array_equal(app.scene.compare_line.points, measured_pts)
    a.model.value = "paper"
    wait_for(lambda: app.state.scenario.aero == "paper")
    wait_for(lambda: "measured" in a.comparison.content, what="the overlay to swap models")
    # Spin decay reaches the scenario.
    a.spin_decay.value = 20.0
    wait_for(lambda: app.state.scenario.spin_decay_s == 20.0)
    # Back to the default's air; the overlay goes with its checkbox.
    a.compare.value = False
    wait_for(lambda: not app.scene.compare_line.visible)
    c.whatif_on.value = False
    app.controls.c.scenario.value = "paper"
    wait_for(lambda: app.state.scenario.name == "paper")
    assert a.model.value == "paper" and a.spin_decay.value == 0.0  # synced from the file
    app.controls.c.scenario.value = "default"
    wait_for(lambda: app.state.scenario.name == "default" and a.model.value == "measured")


def test_a_player_gets_the_chance_of_scoring_and_the_forgiving_kick(app):
    reset(app)
    c = app.controls.c
    c.player.value = "academy"
    wait_for(lambda: app.state.player is not None and app.state.player.name == "academy")
    assert tuple(app.state.search_bounds()[0]) == (12.0, 28.0)  # the player's speed limits
    solve_and_wait(app)
    wait_for(lambda: app.state.robustness is not None, what="the Monte Carlo")
    r = app.state.robustness
    assert "Out of 100 tries" in app.panels.robustness.content
    assert "academy" in app.panels.robustness.content
    wait_for(lambda: "P(goal)" in app.panels.result.content, what="P(goal) on the card")
    # The copies' crossings are drawn on the goal line with their ellipse.
    assert app.scene.cloud.visible and app.scene.ellipse.visible
    pts = app.scene.cloud.points
    assert len(pts) == len(r.crossings_m) and np.allclose(pts[:, 0], 0.03)
    needle_p = r.p_goal
    # The forgiving objective scores more often, and says so beside the needle's figure.
    c.objective.value = "forgiving: most likely to score"
    wait_for(lambda: app.state.objective == "forgiving")
    solve_and_wait(app)
    wait_for(lambda: app.state.needle_robustness is not None and app.state.robustness is not None)
    assert app.panels.result.content.startswith("### Most forgiving kick: ")
    assert "Why here:" in app.panels.result.content and "P(goal)" in app.panels.result.content
    assert "hits your spot exactly" in app.panels.robustness.content
    assert app.state.robustness.p_goal > app.state.needle_robustness.p_goal
    assert app.state.robustness.p_goal > needle_p
    report = json.loads(app.coaching.kick_json())
    assert report["objective"] == "forgiving" and "robustness" in report
    header, row = app.coaching.kick_csv().decode().splitlines()
    assert "p_goal" in header.split(",") and row.startswith("default,forgiving,")
    c.objective.value = "needle: hit the target"
    c.player.value = "none (the scenario's ranges)"
    wait_for(lambda: app.state.player is None and not app.scene.cloud.visible)


def test_measured_kicks_fly_against_the_optimum_and_calibrate_the_player(app):
    from pathlib import Path

    reset(app)
    k = app.coaching.c
    k.speed.value = 97.0
    k.launch.value = 16.0
    k.azimuth.value = -3.0
    k.spin.value = 600.0
    k.tilt.value = 95.0
    k.add.value = True  # a click
    wait_for(lambda: len(app.state.flown) == 1, what="the entered kick to fly")
    assert app.scene.session_lines.visible
    assert "entered 1" in k.note.content
    # The contact point instead of the spin: struck right of centre, it curls left.
    k.use_contact.value = True
    k.contact_left.value = -2.5
    k.contact_up.value = 0.5
    k.add.value = True
    wait_for(lambda: len(app.state.flown) == 2)
    assert 0 < app.state.measured[1].terms.axis_tilt_deg < 180
    k.use_contact.value = False
    # A session CSV with a bad line: the good rows load, the bad line is named.
    csv_path = Path(__file__).resolve().parent.parent / "assets" / "sessions" / "example.csv"
    text = csv_path.read_text() + "kick 13,fast,20,-5,500,150\n"
    app.coaching.import_csv("session.csv", text.encode())
    wait_for(lambda: len(app.state.flown) == 14, what="the session to fly")
    assert app.state.session_errors[0][0] == 14
    # The worker stores the flown session before it redraws the note: wait for the words.
    wait_for(lambda: "line 14 skipped" in k.note.content, what="the bad line named in the note")
    solve_and_wait(app)
    wait_for(lambda: "optimum (his kind of kick): nothing" not in k.note.content and any(
        w in k.note.content for w in ("km/h faster", "km/h slower", "further", "higher",
                                      "lower", "spin")),
             what="corrections against the solved kick, in words")
    assert "kind of kick): +" not in k.note.content and "kind of kick): -" not in k.note.content
    assert "cm from the target" in k.note.content and ", miss " not in k.note.content
    # Calibrate the player from the session: its spread becomes the scatter.
    app.controls.c.player.value = "academy"
    wait_for(lambda: app.state.player is not None)
    k.calibrate.value = True
    wait_for(lambda: "calibrated" in app.state.player.name, what="the calibrated profile")
    speeds = [m.terms.speed_mps for m in app.state.measured]
    assert app.state.player.scatter.speed_mps == pytest.approx(np.std(speeds, ddof=1))
    assert app.state.player.name in app.controls.c.player.options
    assert app.coaching.session_csv().decode().count("\n") == 15  # header + 14 kicks
    k.clear.value = True
    wait_for(lambda: not app.state.flown and not app.scene.session_lines.visible)
    app.controls.c.player.value = "none (the scenario's ranges)"
    wait_for(lambda: app.state.player is None)


def test_the_app_reads_its_own_session_export_back(app):
    """Issue 21: the session CSV the app's Export writes, uploaded again, is the same
    session: the same file, every column (the observed ones too)."""
    from pathlib import Path

    k = app.coaching.c
    wait_for(lambda: not app.state.solving, what="an idle worker")
    if app.state.best is None:  # the test before changed the player: solve again
        solve_and_wait(app)
    example = (Path(__file__).resolve().parent.parent / "assets" / "sessions" / "example.csv")
    header, *rows = example.read_text().strip().splitlines()
    text = "\n".join([header + ",cross_y_m,cross_z_m,flight_time_s"]
                     + [r + ",,," for r in rows]
                     + ["seen,27.1,16.3,-6.4,620,150,-2.412,1.873,0.912"]) + "\n"
    app.coaching.import_csv("first.csv", text.encode())
    wait_for(lambda: len(app.state.flown) == 13, what="the session to fly")
    first = app.coaching.session_csv()
    assert b"-2.412,1.873,,,0.912" in first  # crossing, no landing, time
    k.clear.value = True
    wait_for(lambda: not app.state.flown, what="the session cleared")
    app.coaching.import_csv("freekick-session.csv", first)
    wait_for(lambda: len(app.state.flown) == 13, what="the export to fly")
    assert not app.state.session_errors
    assert app.coaching.session_csv() == first
    k.clear.value = True
    wait_for(lambda: not app.state.flown)
