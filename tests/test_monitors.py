"""Issue 21: TrackMan-style and FlightScope-style exports read as sessions, with the
signs flipped into the model's frame (their launch direction and spin axis are
positive to the right; freekick's azimuth and tilt to the left) and ball speed in the
unit the file names. A kick launched to the right flies right."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from physics.coaching.session import SessionError, read_csv
from physics.flight import simulate
from physics.kick import from_launch_terms
from physics.scenario import load

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = load("default")

TRACKMAN = """Date,Player,Shot,Ball Speed,Launch Angle,Launch Direction,Spin Rate,Spin Axis,Carry
,,,[mph],[deg],[deg],[rpm],[deg],[yds]
2026-12-01,Sam,1,60.0,16.0,0.0,600,0.0,30
2026-12-01,Sam,2,60.0,16.0,6.0,600,0.0,30
2026-12-01,Sam,3,60.0,16.0,0.0,600,40.0,30
2026-12-01,Sam,4,60.0,16.0,0.0,600,-40.0,30
2026-12-01,Sam,5,fast,16.0,0.0,600,0.0,30
"""
FLIGHTSCOPE = """Shot,Ball (km/h),Launch V (°),Launch H (°),Spin (rpm),Spin Axis (°),Carry (m)
1,96.6,16.0,0.0,600,0.0,28
2,96.6,16.0,6.0 R,600,0.0,28
3,96.6,16.0,6.0 L,600,0.0,28
4,96.6,16.0,0.0,600,40.0 R,28
"""


def lateral_m(kick) -> float:
    """Where the flight ends across the goal (+ the kicker's right, the frame's +y),
    against the line from the ball to the target."""
    flight = simulate(DEFAULT, from_launch_terms(kick.terms, DEFAULT.ball_position_m,
                                                  DEFAULT.target_m))
    return float(flight.end_m[1])


def test_a_trackman_export_reads_with_its_units_row_and_signs_flipped():
    s = read_csv(TRACKMAN)
    assert [k.label for k in s.kicks] == ["1", "2", "3", "4"]
    assert s.errors == [(7, "column 'Ball Speed' is not a number: 'fast'")]
    k = s.kicks[1].terms
    assert k.speed_mps == pytest.approx(60 * 0.44704)
    assert k.launch_deg == 16.0 and k.spin_rpm == 600
    assert k.azimuth_deg == -6.0  # 6 deg right of the target line
    assert s.kicks[2].terms.axis_tilt_deg == -40.0  # curves right: tilt to the right
    straight, right, curve_right, curve_left = (lateral_m(k) for k in s.kicks)
    # Launched right, it flies right; spin axis + curves right, - curves left.
    assert right > straight + 1.0
    assert curve_right > straight + 0.5 and curve_left < straight - 0.5


def test_a_flightscope_export_reads_km_h_and_its_r_and_l():
    s = read_csv(FLIGHTSCOPE)
    assert not s.errors and len(s.kicks) == 4
    assert s.kicks[0].terms.speed_mps == pytest.approx(96.6 / 3.6)
    assert [k.terms.azimuth_deg for k in s.kicks[:3]] == [0.0, -6.0, 6.0]
    assert s.kicks[3].terms.axis_tilt_deg == -40.0
    straight, right, left, curve_right = (lateral_m(k) for k in s.kicks)
    assert right > straight + 1.0 > left + 2.0
    assert curve_right > straight + 0.5


def test_a_unit_in_the_header_and_one_that_is_not_a_speed():
    s = read_csv("Ball Speed (m/s),Launch Angle,Launch Direction,Spin Rate,Spin Axis\n"
                 "25,15,-3,500,-20\n")
    assert s.kicks[0].terms.speed_mps == 25.0 and s.kicks[0].terms.azimuth_deg == 3.0
    assert s.kicks[0].terms.axis_tilt_deg == 20.0
    with pytest.raises(SessionError, match="does not say ball speed's unit"):
        read_csv("Ball Speed,Launch Angle,Launch Direction,Spin Rate,Spin Axis\n"
                 "25,15,-3,500,-20\n")
    with pytest.raises(SessionError, match="'furlongs' is not one freekick reads"):
        read_csv("Ball Speed (furlongs),Launch Angle,Launch Direction,Spin Rate,Spin Axis\n"
                 "25,15,-3,500,-20\n")


def test_an_unknown_header_is_one_line_naming_what_it_reads(tmp_path):
    with pytest.raises(SessionError) as info:
        read_csv("Velocity,Elevation,Heading\n25,15,3\n")
    message = str(info.value)
    assert "\n" not in message
    assert "speed_mps" in message and "Launch Direction" in message and "TrackMan" in message
    path = tmp_path / "odd.csv"
    path.write_text("Velocity,Elevation,Heading\n25,15,3\n")
    r = subprocess.run([sys.executable, "-m", "app.cli", "session", str(path)],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and "Launch Direction" in r.stderr
    assert r.stderr.startswith("freekick session: error: ")


# --------------------------------------------------------------------------- issue 30

TM_HEAD = "Shot,Ball Speed (mph),Launch Angle,Launch Direction,Spin Rate,Spin Axis\n"


def test_a_header_and_a_units_row_that_disagree_are_refused_and_ones_that_agree_read():
    with pytest.raises(SessionError, match="line 2: the header says ball speed in mph, "
                                           "the units row under it says km/h"):
        read_csv(TM_HEAD + ",[km/h],[deg],[deg],[rpm],[deg]\n1,60,16,0,600,0\n")
    s = read_csv(TM_HEAD + ",[mph],[deg],[deg],[rpm],[deg]\n1,60,16,0,600,0\n")
    assert s.kicks[0].terms.speed_mps == pytest.approx(60 * 0.44704) and not s.errors


@pytest.mark.parametrize("header", [
    "Shot,Ball Speed (mph),Ball Speed (mph),Launch Angle,Launch Direction,Spin Rate,Spin Axis",
    "Shot,Ball Speed (mph),Ball Speed (km/h),Launch Angle,Launch Direction,Spin Rate,Spin Axis",
    "Shot,Ball Speed (mph),Launch Angle,Launch Direction,Spin Rate,Spin Axis,Spin Axis",
    # FlightScope's name beside TrackMan's: still two columns for one quantity
    "Shot,Ball Speed (mph),Ball (km/h),Launch Angle,Launch Direction,Spin Rate,Spin Axis",
    "Shot,Ball Speed (mph),Launch Angle,Launch Direction,Launch H,Spin Rate,Spin Axis",
])
def test_two_columns_for_one_quantity_are_refused(header):
    cells = header.count(",")
    with pytest.raises(SessionError, match="2 columns for .*which one to read is not clear"):
        read_csv(header + "\n" + ",".join(["1"] + ["10"] * cells) + "\n")


def test_a_first_row_of_dashes_is_a_kick_with_no_readings_not_a_units_row():
    s = read_csv(TM_HEAD + "1,-,-,-,-,-\n2,60,16,0,600,0\n")
    assert [k.label for k in s.kicks] == ["2"]
    assert s.kicks[0].terms.speed_mps == pytest.approx(60 * 0.44704)  # mph, the header's
    assert s.errors == [(2, "column 'Ball Speed (mph)' has no reading in this row")]
    with pytest.raises(SessionError, match="does not say ball speed's unit"):  # not '-' as one
        read_csv("Shot,Ball Speed,Launch Angle,Launch Direction,Spin Rate,Spin Axis\n"
                 "1,-,-,-,-,-\n2,60,16,0,600,0\n")


@pytest.mark.parametrize("axis", ["1e308", "270", "-180.5", "inf"])
def test_a_spin_axis_outside_a_half_turn_is_refused_not_wrapped(axis):
    s = read_csv(TM_HEAD + f"1,60,16,0,600,{axis}\n")
    assert not s.kicks and len(s.errors) == 1 and s.errors[0][0] == 2
    assert "Spin Axis" in s.errors[0][1]


def test_flightscope_sign_and_side_together_are_refused():
    s = read_csv("Shot,Ball (km/h),Launch V,Launch H,Spin (rpm),Spin Axis\n"
                 "1,96,16,-3.2 L,600,0\n2,96,16,+3.2 R,600,0\n3,96,16,3.2 L,600,-5 R\n"
                 "4,96,16,3.2 L,600,0\n")
    assert [k.label for k in s.kicks] == ["4"] and s.kicks[0].terms.azimuth_deg == 3.2
    assert [line for line, _ in s.errors] == [2, 3, 4]
    assert all("both a sign and a side" in why for _, why in s.errors)


def test_a_unit_after_a_comma_is_read():
    s = read_csv('Shot,"Ball Speed, km/h",Launch Angle,Launch Direction,Spin Rate,Spin Axis\n'
                 "1,90,16,0,600,0\n")
    assert s.kicks[0].terms.speed_mps == pytest.approx(25.0)


@given(st.text(alphabet="0123456789١٢٣０１２_.", min_size=1, max_size=6))
def test_a_reading_is_plain_ascii_digits(text):
    s = read_csv(TM_HEAD + f"1,{text},16,0,600,0\n")
    plain = text.isascii() and "_" not in text
    try:
        float(text)
        number = plain
    except ValueError:
        number = False
    if number and 0 < float(text) * 0.44704 * 3.6 <= 216:
        assert len(s.kicks) == 1
    else:
        assert not s.kicks and len(s.errors) == 1


UNITS = {"mph": 0.44704, "km/h": 1 / 3.6, "kph": 1 / 3.6, "m/s": 1.0, None: None}


@given(header=st.sampled_from(list(UNITS)), row=st.sampled_from(list(UNITS)),
       value=st.integers(20, 50))  # a kick in any of the units (50 m/s is 180 km/h)
def test_ball_speed_is_read_in_the_one_unit_given_or_refused(header, row, value):
    head = "Ball Speed" + (f" ({header})" if header else "")
    units = f",[{row}],[deg],[deg],[rpm],[deg]\n" if row else ""
    text = (f"Shot,{head},Launch Angle,Launch Direction,Spin Rate,Spin Axis\n" + units
            + f"1,{value},16,0,600,0\n")
    factors = {UNITS[u] for u in (header, row) if u is not None}
    if len(factors) == 1:
        s = read_csv(text)
        assert s.kicks[0].terms.speed_mps == pytest.approx(value * factors.pop())
    else:
        with pytest.raises(SessionError, match="which is meant" if factors else "unit"):
            read_csv(text)
