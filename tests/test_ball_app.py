"""The ball in the app, in-process: the Ball picker of Air & model, and Calibrate
ball from session on an uploaded session with observed crossings."""

import time
from types import SimpleNamespace

import pytest
import viser
from viser_clients import wait_for

from app.gui.main import build_app
from physics.ball import default_ball, load_ball, shipped_balls
from physics.coaching.ball_fit import predict
from physics.coaching.session import MeasuredKick, Observed
from physics.kick import LaunchTerms


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    wait_for(lambda: a.worker.ready.is_set(), what="warm-up")
    yield a
    a.stop()
    server.stop()


def test_the_ball_picker_flies_the_picked_ball(app):
    a = app.air.c
    assert set(shipped_balls()) <= set(a.ball.options)
    assert a.ball.value == "match-modern" and "Ball **match-modern**" in a.air.content
    a.ball.value = "jabulani"
    wait_for(lambda: app.state.scenario.ball_type.name == "jabulani", what="the Jabulani")
    assert app.state.scenario.ball_type == load_ball("jabulani")
    wait_for(lambda: "Ball **jabulani**" in a.air.content)
    # A label the browser made up is refused on the server; the scenario keeps its ball.
    a.ball.value = "a ball from nowhere"
    time.sleep(0.3)
    assert app.state.scenario.ball_type.name == "jabulani"
    assert a.ball.value == "jabulani"  # the field shows the ball really used
    a.ball.value = "match-modern"
    wait_for(lambda: app.state.scenario.ball_type == default_ball())


def _observed_session(scenario, truth) -> str:
    terms = [LaunchTerms(26.0, 19.0, 8.0, 450.0, 90.0), LaunchTerms(28.0, 17.0, -6.0, 500.0, -90.0),
             LaunchTerms(24.0, 21.0, 3.0, 300.0, 60.0), LaunchTerms(27.0, 15.0, 0.0, 0.0, 0.0)]
    kicks = [MeasuredKick(0, f"k{i}", t, Observed((0.0, 1.0))) for i, t in enumerate(terms)]
    seen = predict(scenario, truth, kicks)
    rows = ["label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,cross_y_m,cross_z_m"]
    for k, m in zip(kicks, seen, strict=True):
        t = k.terms
        rows.append(f"{k.label},{t.speed_mps},{t.launch_deg},{t.azimuth_deg},{t.spin_rpm},"
                    f"{t.axis_tilt_deg},{m['cross_y_m']:.4f},{m['cross_z_m']:.4f}")
    rows.append("no observation,25,12,0,400,90,,")
    return "\n".join(rows) + "\n"


def test_calibrate_ball_from_session_fits_and_picks_the_ball(app):
    a = app.air.c
    app.coaching.on_clear(SimpleNamespace(client=None))
    wait_for(lambda: not app.state.measured)
    # Nothing observed yet: said, nothing changes.
    app.air.on_calibrate(SimpleNamespace(client=None))
    assert app.state.scenario.ball_type == default_ball()
    truth = default_ball().scaled(1.1, 1.4)
    app.coaching.import_csv("ours.csv", _observed_session(app.state.scenario, truth).encode())
    wait_for(lambda: len(app.state.measured) == 5, what="the session to load")
    app.air.on_calibrate(SimpleNamespace(client=None))
    wait_for(lambda: app.state.scenario.ball_type.calibration is not None, what="the fit")
    # The worker stores the fitted ball, then tells the panel: wait for the panel's words.
    wait_for(lambda: "more bend" in a.ball_note.content, what="the fit in words")
    b = app.state.scenario.ball_type
    assert b.calibration["kicks"] == 4
    assert b.calibration["drag_multiplier"] == pytest.approx(1.1, rel=0.01)
    assert b.calibration["lift_multiplier"] == pytest.approx(1.4, rel=0.01)
    assert b.name == "match-modern (calibrated, 4 kicks)"
    assert a.ball.value == b.name and b.name in a.ball.options
    assert "10 % more air resistance and 40 % more bend than match-modern" in a.ball_note.content
    # A session whose kicks cannot tell drag from lift: said, and the ball stays.
    app.coaching.on_clear(SimpleNamespace(client=None))
    wait_for(lambda: not app.state.measured)
    app.coaching.import_csv("one.csv", (
        b"speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,cross_y_m,cross_z_m\n"
        b"25,12,5,500,90,-2.0,1.5\n"))
    wait_for(lambda: len(app.state.measured) == 1)
    app.air.on_calibrate(SimpleNamespace(client=None))
    wait_for(lambda: "Not calibrated" in a.ball_note.content, what="the refusal")
    assert "at least 2" in a.ball_note.content
    assert app.state.scenario.ball_type == b
    app.coaching.on_clear(SimpleNamespace(client=None))
    a.ball.value = "match-modern"
    wait_for(lambda: app.state.scenario.ball_type == default_ball())
