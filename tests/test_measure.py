"""A kick measured from a video (physics/measure, `freekick measure`): synthetic
clips rendered from the model with a known kick and a known camera, the kick
recovered within the issue's tolerances with honest standard errors; bad clips
and bad taps refused in one line.

The clips are short to keep the suite quick (docs/measure.md gives the accuracy
at 720p and 1080p, 30-120 fps): 720p, 60 fps, 1.25 s, mp4v or MJPEG, with
motion blur, a rolling shutter (8 ms readout, not told to the fit), noise, and
taps half a pixel off (the corners read off the still, zoomed in; docs/measure.md
gives the error with taps a pixel off).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main
from physics.kick import LaunchTerms, from_launch_terms
from physics.measure import MeasureError
from physics.measure.camera import Camera, Taps, goal_corners_m, solve_camera
from physics.measure.fit import FlightModel, measure_clip
from physics.measure.render import ClipSpec, render_clip, tripod_camera
from physics.scenario import load

WIDTH, HEIGHT = 1280, 720
FPS = 60.0
READOUT_S = 0.008
TAP_NOISE_PX = 0.5

# Five kicks from 18-30 m: (name, the ball's spot (x, y), launch-monitor terms);
# the launch and azimuth aim each at a point of the goal mouth.
KICKS = [
    ("driven", (20.0, -2.0), LaunchTerms(30.0, 4.87, -4.01, 250.0, 0.0)),
    ("curler", (22.0, 3.0), LaunchTerms(26.0, 15.31, -10.62, 650.0, 75.0)),
    ("dipper", (25.0, 0.0), LaunchTerms(30.0, 24.92, -10.05, 450.0, 180.0)),
    ("knuckle", (30.0, -3.0), LaunchTerms(31.0, 9.31, -11.84, 15.0, 30.0)),
    # Into the goal 1.8 m inside the post, 1.5 m up: a curler into the top corner from
    # 18 m passes in front of the frame for its last frames, which are dropped, and its
    # speed is then 4 % off (docs/measure.md, limits).
    ("near curler", (18.0, 1.0), LaunchTerms(24.0, 12.31, -10.85, 550.0, 65.0)),
]
# Behind the ball, and 30 degrees round to its side.
CAMERAS = [("behind", 0.0), ("side", 30.0)]
CASES = [(k, c) for k in range(len(KICKS)) for c in range(len(CAMERAS))]


def scenario_at(spot):
    return load("default").replace(ball_position_m=(spot[0], spot[1], 0.11))


def taps_for(camera: Camera, scenario, noise_px: float, seed: int) -> Taps:
    world = np.vstack([goal_corners_m(scenario.goal_width_m, scenario.goal_height_m),
                       np.array(scenario.ball_position_m)[None, :]])
    uv, _ = camera.project(world)
    uv = uv + np.random.default_rng(seed).normal(0.0, noise_px, uv.shape)
    return Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4]))


def true_bend(scenario, t: LaunchTerms) -> float:
    tilt = math.radians(t.axis_tilt_deg)
    x = np.array([t.speed_mps, t.launch_deg, t.azimuth_deg, t.spin_rpm * math.cos(tilt),
                  t.spin_rpm * math.sin(tilt), 0.0])
    return FlightModel(scenario).bend_left_m(x)


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """Every case rendered and measured once: (case, truth, measurement)."""
    folder = tmp_path_factory.mktemp("clips")
    out = {}
    for i, (k, c) in enumerate(CASES):
        name, spot, terms = KICKS[k]
        scenario = scenario_at(spot)
        kick = from_launch_terms(terms, scenario.ball_position_m, scenario.target_m)
        camera = tripod_camera(scenario, CAMERAS[c][1], WIDTH, HEIGHT, 60.0)
        codec = "MJPG" if i % 3 == 2 else "mp4v"
        spec = ClipSpec(fps=FPS, strike_s=0.1, duration_s=1.25, readout_s=READOUT_S,
                        noise_sd=3.0, codec=codec, quality=75, seed=i)
        path = folder / f"case{i}{'.avi' if codec == 'MJPG' else '.mp4'}"
        truth = render_clip(scenario, kick, camera, spec, path)
        m = measure_clip(path, taps_for(camera, scenario, TAP_NOISE_PX, i), scenario)
        out[(k, c)] = (scenario, terms, truth, m, path)
    return out


@pytest.mark.parametrize("case", CASES, ids=[f"{KICKS[k][0]}-{CAMERAS[c][0]}"
                                             for k, c in CASES])
def test_the_kick_is_recovered_within_the_tolerances(measured, case):
    scenario, terms, truth, m, _ = measured[case]
    got = m.terms
    assert abs(got.speed_mps - terms.speed_mps) <= 0.03 * terms.speed_mps
    assert abs(got.launch_deg - terms.launch_deg) <= 1.0
    assert abs(got.azimuth_deg - terms.azimuth_deg) <= 1.0
    assert abs(m.bend_left_m - true_bend(scenario, terms)) <= 0.3
    # The fit used the flight, and reproduces it to about a pixel.
    assert m.frames_used >= 20
    assert m.residual_px < 2.0
    assert abs(m.strike_s - 0.1) < 1.0 / FPS


def test_the_true_kick_lies_within_two_standard_errors_in_nine_cases_of_ten(measured):
    inside, total = 0, 0
    for scenario, terms, _, m, _ in measured.values():
        checks = [(m.terms.speed_mps - terms.speed_mps, m.se["speed_mps"]),
                  (m.terms.launch_deg - terms.launch_deg, m.se["launch_deg"]),
                  (m.terms.azimuth_deg - terms.azimuth_deg, m.se["azimuth_deg"]),
                  (m.terms.spin_rpm - terms.spin_rpm, m.se["spin_rpm"]),
                  (m.bend_left_m - true_bend(scenario, terms), m.se["bend_left_m"])]
        for err, se in checks:
            assert se > 0
            inside += abs(err) <= 2.0 * se
            total += 1
    assert inside >= 0.9 * total, f"{inside} of {total} within two standard errors"


def test_the_uncertainty_is_said_in_a_coachs_words(measured):
    _, terms, _, m, _ = measured[(1, 0)]
    words = m.words()
    assert words.startswith(f"about {m.speed_kmh:.0f} km/h, give or take ")
    assert "curls" not in words or "left" in words
    js = m.to_json()
    assert js["speed_kmh"] == pytest.approx(3.6 * m.terms.speed_mps)
    assert len(js["track"]) == m.frames_used


def test_freekick_measure_prints_the_kick_as_json(measured, capsys):
    scenario, terms, truth, m, path = measured[(0, 0)]
    # The CLI takes the scenario from a file, here the shipped one with the spot moved.
    spot_file = path.parent / "spot.json"
    spot_file.write_text(json.dumps(scenario.to_json()))
    taps = taps_for(truth.camera, scenario, TAP_NOISE_PX, 0)
    corners = ";".join(f"{u:.2f},{v:.2f}" for u, v in taps.corners_px)
    code = main(["measure", str(path), "--corners", corners, "--ball-px",
                 f"{taps.ball_px[0]:.2f},{taps.ball_px[1]:.2f}", "--scenario", str(spot_file),
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["speed_kmh"] == pytest.approx(3.6 * terms.speed_mps, rel=0.03)
    assert out["standard_errors"]["speed_kmh"] > 0
    assert out["frames_used"] == len(out["track"]) >= 20
    assert set(out["track"][0]) == {"t_s", "u_px", "v_px"}
    assert out["residual_px"] < 2.0
    # The same measurement as the library's (the fixture's taps are these, rounded to a
    # hundredth of a pixel: the streak fits start from the camera they give, and land
    # within their own tolerance of the same ball, a tenth of the speed's SE apart).
    assert out["speed_kmh"] == pytest.approx(m.speed_kmh, rel=5e-3)
    assert out["limits"] == list(m.limits) and out["spin_measurable"] == m.spin_measurable


def test_the_text_output_has_the_terms_the_uncertainty_and_the_track(measured):
    from app.cli.measure import summary_lines

    _, _, _, m, path = measured[(1, 1)]
    text = "\n".join(summary_lines(m, path.name))
    for words in ("km/h  +/-", "launch", "azimuth", "rpm   +/-", "axis tilt", "bend",
                  "in words: about", "track (t s, u px, v px):"):
        assert words in text
    assert len(text.splitlines()) == 12 + len(m.notes) + len(m.limits) + m.frames_used
    assert any(line.startswith("  limit: blur, noise, light and compression")
               for line in text.splitlines())


# --- bad input: one line, exit 2 ------------------------------------------------


def small_clip(tmp_path, fps=60.0, duration_s=1.3, name="small.mp4"):
    scenario = scenario_at((22.0, 0.0))
    kick = from_launch_terms(LaunchTerms(27.0, 14.0, 0.0, 500.0, 60.0),
                             scenario.ball_position_m, scenario.target_m)
    camera = tripod_camera(scenario, 0.0, 480, 270, 60.0)
    spec = ClipSpec(fps=fps, strike_s=min(0.15, duration_s / 2), duration_s=duration_s)
    render_clip(scenario, kick, camera, spec, tmp_path / name)
    return tmp_path / name, taps_for(camera, scenario, 0.0, 0), scenario


def cli_error(capsys, path, taps: Taps, *extra):
    corners = ";".join(f"{u:.2f},{v:.2f}" for u, v in taps.corners_px)
    code = main(["measure", str(path), "--corners", corners, "--ball-px",
                 f"{taps.ball_px[0]:.2f},{taps.ball_px[1]:.2f}", *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_a_file_that_is_no_video_is_refused(tmp_path, capsys):
    path = tmp_path / "kick.mp4"
    path.write_bytes(b"\x00\x01not a video at all" * 500)
    taps = Taps(((100, 200), (100, 100), (300, 100), (300, 200)), (200, 250))
    err = cli_error(capsys, path, taps)
    assert "does not decode" in err or "no frame decodes" in err


def test_a_missing_file_and_an_empty_file_are_refused(tmp_path, capsys):
    taps = Taps(((100, 200), (100, 100), (300, 100), (300, 200)), (200, 250))
    assert "no video file" in cli_error(capsys, tmp_path / "none.mp4", taps)
    (tmp_path / "empty.mp4").write_bytes(b"")
    assert "empty" in cli_error(capsys, tmp_path / "empty.mp4", taps)


def test_too_low_a_frame_rate_is_refused(tmp_path, capsys):
    path, taps, _ = small_clip(tmp_path, fps=15.0)
    assert "at least 24 fps" in cli_error(capsys, path, taps)


def test_too_few_frames_are_refused(tmp_path, capsys):
    path, taps, _ = small_clip(tmp_path, duration_s=0.1)
    assert "at least 8 are needed" in cli_error(capsys, path, taps)


def test_a_clip_cut_before_the_flight_is_too_few_frames_in_flight(tmp_path, capsys):
    # The clip ends 0.1 s after the strike: the ball is seen in about 5 frames.
    path, taps, _ = small_clip(tmp_path, duration_s=0.25)
    err = cli_error(capsys, path, taps)
    assert "the fit needs at least 8" in err or "no ball found" in err


def test_no_ball_where_the_ball_was_tapped(tmp_path, capsys):
    path, taps, _ = small_clip(tmp_path)
    grass = Taps(taps.corners_px, (taps.ball_px[0] + 120.0, taps.ball_px[1]))
    assert "no ball found" in cli_error(capsys, path, grass)


def test_corners_in_the_wrong_order_make_no_goal(tmp_path, capsys):
    path, taps, _ = small_clip(tmp_path)
    c = taps.corners_px
    crossed = Taps((c[0], c[2], c[1], c[3]), taps.ball_px)
    assert "do not make a goal" in cli_error(capsys, path, crossed)
    mirrored = Taps((c[3], c[2], c[1], c[0]), taps.ball_px)
    err = cli_error(capsys, path, mirrored)
    assert "goal" in err


@pytest.mark.parametrize("corners, words", [
    ("1,2;3,4;5,6", "needs 4 pixels"),
    ("1,2;3,4;5,6;7", "needs a pixel as u,v"),
    ("1,2;3,4;5,6;x,8", "must be numbers"),
    ("1,2;3,4;5,6;nan,8", "must be numbers"),
    ("1,2;3,4;5,6;1e999,8", "finite"),
    ("1,2;3,4;5,6;١٠,8", "must be numbers"),  # Arabic-Indic digits: float() takes them
    ("1,2;3,4;5,6;１０,8", "must be numbers"),  # full width
    ("1,2;3,4;5,6;1_0,8", "must be numbers"),
])
def test_bad_corner_text_is_one_line(tmp_path, capsys, corners, words):
    code = main(["measure", str(tmp_path / "x.mp4"), "--corners", corners, "--ball-px", "1,2"])
    err = capsys.readouterr().err
    assert code == 2 and words in err and err.count("\n") == 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.floats(-50, 1010), st.floats(-50, 590)), min_size=4,
                max_size=4),
       st.tuples(st.floats(0, 960), st.floats(0, 540)))
def test_any_four_corners_give_a_camera_or_one_measure_error(corners, ball):
    scenario = load("default")
    try:
        fit = solve_camera(Taps(tuple(corners), ball), 960, 540, scenario.ball_position_m,
                           scenario.goal_width_m, scenario.goal_height_m)
    except MeasureError as exc:
        assert "\n" not in str(exc)
        return
    assert fit.tap_residual_px <= 8.0
    assert fit.camera.position_m[0] > 0


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=60))
def test_any_corner_text_parses_or_is_a_usage_error(text):
    from app.cli.common import UsageError
    from app.cli.measure import parse_corners

    try:
        corners = parse_corners(text)
    except UsageError as exc:
        assert "\n" not in str(exc)
        return
    assert len(corners) == 4 and all(math.isfinite(v) for c in corners for v in c)


def test_the_camera_is_recovered_from_exact_taps():
    scenario = scenario_at((25.0, 2.0))
    for side in (0.0, 30.0):
        cam = tripod_camera(scenario, side, 1280, 720, 55.0)
        fit = solve_camera(taps_for(cam, scenario, 0.0, 0), 1280, 720,
                           scenario.ball_position_m, 7.32, 2.44)
        assert fit.camera.focal_px == pytest.approx(cam.focal_px, rel=1e-6)
        assert np.allclose(fit.camera.position_m, cam.position_m, atol=1e-4)
