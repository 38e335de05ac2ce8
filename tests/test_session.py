"""Measured kicks: the CSV import (good and bad rows), the contact point, the
correction in the player's words, the session summary and calibration, exports."""

import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from physics.chance import evaluate
from physics.coaching.export import (
    SESSION_COLUMNS,
    kick_report,
    png_bytes,
    session_csv,
    session_json,
)
from physics.coaching.session import (
    MeasuredKick,
    SessionError,
    calibrate,
    correction,
    fly_session,
    read_csv,
    spin_from_contact,
    summary,
)
from physics.flight import simulate
from physics.kick import LaunchTerms, from_launch_terms, strike
from physics.player import load_player
from physics.scenario import load
from physics.solvers import solve

DEFAULT = load("default")
EXAMPLE = Path(__file__).resolve().parent.parent / "assets" / "sessions" / "example.csv"

HEADER = ("label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,"
          "contact_left_cm,contact_up_cm")
MIXED = HEADER + """
good,26,15,-3,700,95,,
by contact,25,14,-2,,,-2.5,1.0
letters,abc,14,-2,600,90,,
no launch,27,,-2,600,90,,
negative,-3,14,-2,600,90,,
off the ball,25,14,-2,,,15,0
no spin,25,14,-2,,,,
extra,25,14,-2,600,90,,,7

in km/h too,27.5,16.5,-4,650,85
"""


def test_a_session_keeps_its_good_rows_and_names_the_bad_lines():
    s = read_csv(MIXED)
    assert [k.label for k in s.kicks] == ["good", "by contact", "in km/h too"]
    assert [k.line for k in s.kicks] == [2, 3, 11]
    errors = dict(s.errors)
    assert set(errors) == {4, 5, 6, 7, 8, 9}
    assert "'speed_mps' is not a number" in errors[4]
    assert "'launch_deg' is missing" in errors[5]
    assert "speed must be positive" in errors[6]
    assert "off the ball" in errors[7]
    assert "contact point" in errors[8]
    assert "more cells" in errors[9]


@pytest.mark.parametrize("text, words", [
    ("", "empty"),
    ("speed,launch_deg,azimuth_deg\n1,2,3\n", "unknown column"),
    ("launch_deg,azimuth_deg\n1,2\n", "speed_mps"),
    ("speed_kmh,azimuth_deg\n90,2\n", "launch_deg"),
])
def test_a_file_without_a_usable_header_is_refused(text, words):
    with pytest.raises(SessionError, match=words):
        read_csv(text)


def test_the_contact_point_gives_back_the_strikes_spin():
    for terms in (LaunchTerms(26, 15, -3, 700, 95), LaunchTerms(22, 8, 4, 400, -60)):
        kick = from_launch_terms(terms, DEFAULT.ball_position_m, DEFAULT.target_m)
        hit = strike(kick, DEFAULT.ball_radius_m)
        rpm, tilt = spin_from_contact(terms.speed_mps, terms.launch_deg, hit.left_m * 100,
                                      hit.up_m * 100, DEFAULT.ball_radius_m)
        assert rpm == pytest.approx(terms.spin_rpm, rel=1e-9)
        assert tilt == pytest.approx(terms.axis_tilt_deg, abs=1e-7)
    # Struck right of centre (seen from behind) the ball curls left: tilt near +90.
    _, tilt = spin_from_contact(25, 10, -3.0, 0.0, 0.11)
    assert 80 < tilt < 100


def test_the_correction_speaks_the_players_language():
    measured = LaunchTerms(24.0, 14.0, 1.0, 540.0, 80.0)
    optimum = LaunchTerms(26.1, 13.0, 2.5, 612.0, 88.0)
    text = correction(measured, optimum)
    assert text == ("+2.1 m/s (+8 km/h), aim 1.5 deg further left, launch 1.0 deg lower, "
                    "1.2 rev/s more spin, tilt the spin axis 8 deg anticlockwise "
                    "(seen from behind the ball)")
    assert correction(optimum, optimum) == "nothing: this is the kick"
    # Across the +-180 seam the tilt difference is the short way round.
    assert "10 deg clockwise" in correction(LaunchTerms(25, 10, 0, 500, 175),
                                            LaunchTerms(25, 10, 0, 500, 165))
    assert "10 deg anticlockwise" in correction(LaunchTerms(25, 10, 0, 500, 175),
                                                LaunchTerms(25, 10, 0, 500, -175))


def test_each_kick_flies_and_the_session_calibrates_a_profile():
    session = read_csv(EXAMPLE.read_text())
    assert len(session.kicks) == 12 and not session.errors
    optimum = solve(DEFAULT, "default", seed=0).kick
    flown = fly_session(DEFAULT, session, optimum)
    for f in flown:
        again = simulate(DEFAULT, from_launch_terms(f.kick.terms, DEFAULT.ball_position_m,
                                                    DEFAULT.target_m))
        assert f.flight.outcome == again.outcome and f.flight.cost == again.cost
        assert f.correction
    stats = summary(session.kicks)
    speeds = [k.terms.speed_mps for k in session.kicks]
    assert stats["speed_mps"]["mean"] == pytest.approx(np.mean(speeds))
    assert stats["speed_mps"]["sd"] == pytest.approx(np.std(speeds, ddof=1))
    profile = calibrate(load_player("academy"), session.kicks)
    assert profile.scatter.speed_mps == pytest.approx(np.std(speeds, ddof=1))
    assert profile.max_speed_mps >= max(speeds)
    # The calibrated profile drives the Monte Carlo like any other.
    r = evaluate(DEFAULT, optimum, profile.scatter, n=200, seed=0)
    assert 0.0 <= r.p_goal <= 1.0
    with pytest.raises(ValueError, match="at least 2"):
        calibrate(load_player("academy"), session.kicks[:1])


def test_the_tilt_spread_is_circular():
    kicks = [MeasuredKick(0, "", LaunchTerms(25, 10, 0, 500, t)) for t in (178, -178, 176, -176)]
    s = summary(kicks)["tilt_deg"]
    assert abs(abs(s["mean"]) - 180) < 1e-9
    assert s["sd"] == pytest.approx(3.16, abs=0.05)  # not the 200-odd degrees of a linear SD


def test_exports_are_readable_back():
    session = read_csv(EXAMPLE.read_text())
    flown = fly_session(DEFAULT, session, None)
    rows = list(csv.DictReader(io.StringIO(session_csv(flown))))
    assert len(rows) == 12 and tuple(rows[0]) == SESSION_COLUMNS
    assert float(rows[0]["speed_mps"]) == session.kicks[0].terms.speed_mps
    assert rows[0]["outcome"] == flown[0].flight.outcome
    data = json.loads(json.dumps(session_json(DEFAULT, flown, [(4, "bad")])))
    assert data["errors"] == [{"line": 4, "message": "bad"}]
    assert len(data["kicks"][0]["trajectory_m"]) == len(flown[0].flight.positions_m)
    result = solve(DEFAULT, "default", seed=0)
    rep = json.loads(json.dumps(kick_report(DEFAULT, result.flight, evaluate(
        DEFAULT, result.kick, load_player("elite").scatter, n=100), load_player("elite"))))
    assert rep["outcome"] == "goal" and 0 <= rep["robustness"]["p_goal"] <= 1
    assert rep["player"]["name"] == "elite" and rep["scenario"]["name"] == "default"


def test_the_png_encoder_writes_an_image_pillow_reads():
    from PIL import Image

    img = np.zeros((20, 30, 3), np.uint8)
    img[:, :, 0] = np.arange(30, dtype=np.uint8)[None, :] * 8
    img[5, 7] = (1, 2, 3)
    back = np.asarray(Image.open(io.BytesIO(png_bytes(img))))
    assert np.array_equal(back, img)
    assert math.isfinite(back.mean())
