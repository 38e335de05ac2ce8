"""The keeper and the wall's players in the app, in-process on a real ViserServer:
the Keeper & wall panel (on/off, profile, position, players, jump, refused
values), the figures drawn to scale, and their dive and jump with the ball."""

import math
import time

import numpy as np
import pytest
import viser
from viser_clients import wait_for as shared_wait_for

from app.gui.main import build_app
from app.gui.panels.keeper import AUTO_PLAYERS
from app.gui.scene import HEAD_R, MAX_WALL_PLAYERS
from physics import keeper as K


def wait_for(predicate, timeout=30.0, what="condition"):
    """tests/viser_clients.py's wait_for with this file's timeout and poll step."""
    shared_wait_for(predicate, timeout, what, step=0.005)


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    notes = []
    a.keeper.notify_client = lambda client, title, body: notes.append((title, body))
    a.notes = notes
    yield a
    a.stop()
    server.stop()


def keeper_on(app, profile="elite"):
    k = app.keeper.c
    k.keeper_on.value = True
    k.profile.value = profile
    k.usual.value = True
    wait_for(lambda: app.state.scenario.keeper is not None
             and app.state.scenario.keeper.profile.name == profile)


def head_top(body) -> float:
    """World height of a standing figure's head top (frames not rotated)."""
    return float(body.root.position[2] + body.head.position[2] + body.head.radius)


def test_the_panel_turns_the_keeper_on_and_off_and_picks_his_profile(app):
    k = app.keeper.c
    fig = app.scene.figures
    keeper_on(app, "elite")
    wait_for(lambda: fig.keeper.root.visible, what="the keeper figure")
    s = app.state.scenario
    assert s.keeper.offset_m is None and s.keeper.reads_curve is None
    assert "elite" in k.note.content and "1.88 m" in k.note.content
    assert k.sideways.disabled  # the usual set-up places him
    assert k.sideways.value == pytest.approx(K.start_y(s, s.keeper), abs=0.01)
    k.profile.value = "youth"
    youth = K.load_profile("youth")
    wait_for(lambda: app.state.scenario.keeper.profile.name == "youth")
    assert k.reads.value == pytest.approx(100 * youth.reads_curve)  # the profile's reading
    # He stands where the physics places him, as tall as his profile (to scale).
    st = K.setup(app.state.scenario, app.state.scenario.keeper)
    wait_for(lambda: np.allclose(fig.keeper.root.position, st.start_xyz_m, atol=1e-6)
             and abs(head_top(fig.keeper) - youth.height_m) < 1e-6, what="the youth keeper")
    # His own place, then what he reads.
    k.usual.value = False
    k.sideways.value = -1.5
    k.depth.value = 2.0
    wait_for(lambda: app.state.scenario.keeper.offset_m == -1.5
             and app.state.scenario.keeper.depth_m == 2.0)
    assert not k.sideways.disabled and "kicker's left" in k.note.content
    k.reads.value = 25.0
    wait_for(lambda: app.state.scenario.keeper.reads_curve == 0.25)
    wait_for(lambda: np.allclose(fig.keeper.root.position[:2], (2.0, -1.5)))
    k.keeper_on.value = False
    wait_for(lambda: app.state.scenario.keeper is None and not fig.keeper.root.visible)
    assert "empty goal" in k.note.content
    keeper_on(app, "elite")


def test_bad_values_are_refused_and_the_control_goes_back(app):
    k = app.keeper.c
    keeper_on(app)
    k.usual.value = False
    wait_for(lambda: app.state.scenario.keeper.offset_m is not None)
    before = app.state.scenario
    good = {h.label: h.value for h in (k.depth, k.sideways, k.reads, k.jump, k.profile,
                                       k.players)}
    n_notes = len(app.notes)
    bad = [(k.depth, math.nan), (k.depth, 9.0), (k.depth, -0.5), (k.sideways, 10.0),
           (k.sideways, math.inf), (k.reads, 150.0), (k.reads, math.nan), (k.jump, -5.0),
           (k.jump, 500.0), (k.profile, "nobody"), (k.players, "12"), (k.players, "0")]
    for handle, value in bad:  # as a client could send them
        handle.value = value
        assert app.state.scenario is before, (handle.label, value)
        assert handle.value == good[handle.label], (handle.label, value)
    assert len(app.notes) == n_notes + len(bad)
    assert all(title == "Not possible" for title, _ in app.notes[n_notes:])
    assert "Off his line must lie between 0 and 5.5 m" in app.notes[n_notes + 1][1]
    assert "unknown choice 'nobody'" in app.notes[n_notes + 9][1]
    k.usual.value = True


def test_the_wall_is_its_players_to_scale_and_keeps_them_when_moved(app):
    k = app.keeper.c
    fig = app.scene.figures
    k.players.value = "5"
    k.jump.value = 40.0
    wait_for(lambda: app.state.scenario.wall.players == 5
             and app.state.scenario.wall.jump_m == pytest.approx(0.4))
    w = app.state.scenario.wall
    wait_for(lambda: sum(b.root.visible for b in fig.players) == 5, what="five players")
    # The worker redraws the figures after it takes the new scenario; wait for the heads too.
    wait_for(lambda: all(float(b.head.position[2] + b.head.radius) == pytest.approx(w.height_m)
                         for b in fig.players[:5]), what="the players' heights")
    assert len(fig.players) == MAX_WALL_PLAYERS and fig.wall_root.visible
    np.testing.assert_allclose(fig.wall_root.position[:2], w.center_xy)
    ys = [float(b.root.position[1]) for b in fig.players[:5]]
    slot = w.width_m / 5
    np.testing.assert_allclose(ys, (np.arange(5) - 2) * slot)  # shoulder to shoulder
    for b in fig.players[:5]:
        assert float(b.head.position[2] + b.head.radius) == pytest.approx(w.height_m)
        assert b.torso.dimensions[1] <= slot
        assert b.head.radius == pytest.approx(HEAD_R * w.height_m)
    # They face the ball.
    yaw = 2 * math.atan2(fig.wall_root.wxyz[3], fig.wall_root.wxyz[0])
    assert yaw == pytest.approx(w.normal_rad(app.state.scenario.ball_position_m[:2]))
    # Moving the wall with the Target & wall sliders keeps its players and its jump.
    app.controls.c.wall_distance.value = 11.0  # the default's wall stands 9.54 m away
    wait_for(lambda: abs(app.state.scenario.wall.center_xy[0] - w.center_xy[0]) > 0.5)
    assert app.state.scenario.wall.players == 5 and app.state.scenario.wall.jump_m == 0.4
    app.controls.c.wall_distance.value = 9.15
    k.players.value = AUTO_PLAYERS
    wait_for(lambda: app.state.scenario.wall.players is None)
    n = app.state.scenario.wall.n_players
    wait_for(lambda: sum(b.root.visible for b in fig.players) == n)
    app.controls.c.wall_on.value = False
    wait_for(lambda: not fig.wall_root.visible, what="no wall, no players")
    app.controls.c.wall_on.value = True
    wait_for(lambda: fig.wall_root.visible and app.state.scenario.wall.jump_m == 0.4)


def test_the_keeper_dives_and_the_wall_jumps_with_the_ball(app):
    k = app.keeper.c
    fig = app.scene.figures
    keeper_on(app)
    k.jump.value = 40.0
    wait_for(lambda: app.state.scenario.wall.jump_m == pytest.approx(0.4))
    wait_for(lambda: not app.state.solving, what="idle worker")
    app.controls.c.method.value = "default"
    assert app.worker.request_solve()
    wait_for(lambda: not app.state.solving, timeout=60, what="the solve")
    flight = app.state.display
    assert flight is not None
    wait_for(lambda: app.animator.opponents is not None
             and app.animator.opponents.flight is flight, what="the animator's plan")
    opp = app.animator.opponents
    st = opp.setup
    assert opp.read_yz_m is not None and "The shown kick" in k.shot.content
    # The plan: standing at the strike, diving after his onset; the wall up mid-jump.
    p0, p1 = opp.keeper_pose(0.0), opp.keeper_pose(min(st.onset_s + 0.3, flight.t_s))
    np.testing.assert_allclose(p0["com_m"], st.start_xyz_m)
    assert np.linalg.norm(np.subtract(p1["com_m"], p0["com_m"])) > 0.3
    assert p1["extend"] == 1.0 and p0["extend"] == 0.0 and p1["lean_rad"] != 0.0
    jump_s = app.state.scenario.wall.jump_duration_s
    assert opp.wall_rise_m(0.0) == 0.0
    assert opp.wall_rise_m(jump_s / 2) == pytest.approx(0.4)
    # The handles the browser draws move as the ball flies.
    start = np.array(st.start_xyz_m)
    seen_rise, seen_dive = 0.0, 0.0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 8.0 and (seen_rise < 0.2 or seen_dive < 0.3):
        seen_rise = max(seen_rise, float(fig.wall_jump.position[2]))
        seen_dive = max(seen_dive, float(np.linalg.norm(fig.keeper.root.position - start)))
        time.sleep(0.005)
    assert seen_rise > 0.2 and seen_dive > 0.3
    # Between replays he is back on his start, and the wall on the ground.
    app.controls.c.play.value = True  # pause
    try:
        with app.state.lock:
            app.state.show(flight)  # restart: the clock goes back to 0
        wait_for(lambda: np.allclose(fig.keeper.root.position, start, atol=1e-6)
                 and float(fig.wall_jump.position[2]) == 0.0, what="the start pose")
    finally:
        app.controls.c.play.value = True



def test_a_kick_at_the_keeper_is_saved_and_the_ball_stops_in_his_hands(app):
    from physics.flight import simulate

    k = app.keeper.c
    keeper_on(app)
    wait_for(lambda: not app.state.solving, what="idle worker")
    assert app.worker.request_solve()  # a kick that beats him where he stands
    wait_for(lambda: not app.state.solving and app.state.best is not None, timeout=60,
             what="the solve")
    kick, end = app.state.best.kick, app.state.best.end_m
    # Put him where that kick crosses the line, a metre out, and show it again.
    k.usual.value = False
    k.depth.value = 1.0
    k.sideways.value = round(float(np.clip(end[1], -3.0, 3.0)), 2)
    wait_for(lambda: app.state.scenario.keeper.offset_m == k.sideways.value)
    flight = simulate(app.state.scenario, kick)
    try:
        app.state.show(flight)
        wait_for(lambda: app.animator.opponents is not None
                 and app.animator.opponents.flight is flight, what="the kick against him")
        opp = app.animator.opponents
        assert opp.save_s is not None and 0.0 < opp.save_s <= flight.t_s
        wait_for(lambda: "**saved**" in k.shot.content, what="the panel to say so")
        # The ball flies, but no further than where he stops it.
        stop = flight.positions_m[min(np.searchsorted(flight.times_s, opp.save_s),
                                      len(flight.times_s) - 1)]
        lowest_x = float(flight.positions_m[0, 0])
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < flight.t_s + 1.5:
            lowest_x = min(lowest_x, float(app.scene.ball.position[0]))
            time.sleep(0.005)
        assert stop[0] - 0.3 < lowest_x < stop[0] + 1.0
    finally:
        app.state.show(None)
        k.usual.value = True
