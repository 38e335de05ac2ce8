"""Validation against measured flights and published figures (docs/validation.md):
Mencke et al.'s two kicks, the lift evidence of issue 18 (assets/validation/
lift_evidence.csv), the rifle-spin law, the ball types against their sources, two
invariants, the ball calibration, and its bad inputs."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from physics.ball import BallError, ball_from_dict, default_ball, load_ball, shipped_balls
from physics.coaching import validation as V
from physics.coaching.ball_fit import BallFitError, fit_ball, predict
from physics.coaching.session import MeasuredKick, Observed, read_csv
from physics.core import kernels
from physics.flight import simulate
from physics.kick import Kick, LaunchTerms, from_launch_terms
from physics.scenario import ScenarioError, from_dict, load
from tests import reference as ref

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def field():
    return V.field_scenario()


# --------------------------------------------------------------- measured flights

def test_the_no_spin_kick_lands_within_one_percent_of_the_measured_range(field):
    c = V.compare(V.mencke_no_spin(), field)
    assert abs(c.range_m - c.data_range_m) / c.data_range_m < 0.01
    assert c.rms_height_m < 0.13  # the apex is 0.14 m high: docs/validation.md
    paper = V.compare(V.mencke_no_spin(), V.field_scenario(aero="paper"))
    assert paper.range_m < c.data_range_m - 1.5  # the paper's ball drops short


def test_the_curve_balls_height_matches_and_its_bend_gap_is_as_documented(field):
    c = V.compare(V.mencke_curve(), field)
    assert c.rms_height_m < 0.05
    # The gap docs/validation.md states and explains: the default ball's lift (the
    # Sheffield fit) bends this kick about 45 % as far as it was measured to go.
    assert 0.65 < c.rms_drift_m < 0.85
    assert c.drift_m > c.data_drift_m + 1.2
    assert c.drift_m < 0.5  # it does curl back right, towards the data


def test_the_ball_calibrated_on_two_end_points_flies_the_rest_of_both_kicks():
    """mencke-2020 was fitted to the curve ball's crossing and the no-spin kick's
    landing only; the 36 other measured points test it."""
    s = V.field_scenario(load_ball("mencke-2020"))
    curve = V.compare(V.mencke_curve(), s)
    assert curve.rms_drift_m <= 0.10 and curve.rms_height_m <= 0.10
    no_spin = V.compare(V.mencke_no_spin(), s)
    assert no_spin.rms_height_m <= 0.12
    assert abs(no_spin.range_m - no_spin.data_range_m) / no_spin.data_range_m < 0.01


def test_a_press_figure_band_beckhams_speed_after_a_second():
    """Carre (Irish Times): 32.2 m/s off the foot with 400 rpm, in the goal about a
    second later at 22.8 m/s. A band of 10 % for a press figure."""
    s = load("default").replace(wall=None, keeper=None, ball_position_m=(60.0, 0.0, 0.11),
                                t_max_s=1.2)
    f = simulate(s, from_launch_terms(LaunchTerms(32.2, 15.0, 0.0, 400.0, 90.0, 0.0),
                                      s.ball_position_m, s.target_m))
    speed = np.linalg.norm(f.velocities_mps[np.searchsorted(f.times_s, 1.0)])
    assert abs(speed - 22.8) / 22.8 < 0.10


# --------------------------------------------------------------- lift evidence

ISSUE_PAPERS = {"goff-carre-2009", "goff-2017", "hong-goff-asai-2018"}


def test_the_lift_evidence_gives_a_number_only_where_it_was_read():
    """assets/validation/lift_evidence.csv: every value has the place it was read,
    and no row that could not be read carries a number (nothing estimated). The
    decision of docs/validation.md ("The bend, with better evidence") rests on none
    of the three papers of issue 18 having given a readable C_L: a C_L transcribed
    from them later fails this test, and the decision must be taken again."""
    rows = V.lift_evidence()
    assert ISSUE_PAPERS <= {e.source for e in rows}
    for e in rows:
        assert e.status in (V.READ, V.NOT_READABLE), e
        assert e.location and e.url.startswith("http"), e
        if e.status == V.READ:
            assert e.value is not None and math.isfinite(e.value), e
        else:
            assert e.value is None, e
    assert not [e for e in rows if e.source in ISSUE_PAPERS and "C_L" in e.quantity
                and e.status == V.READ]


def test_the_default_lift_at_mizotas_spin_parameter_is_the_size_of_their_side_force():
    """Mizota et al. (Sci. Rep. 2013, Fig. 1 caption): machine launches at S = 0.03
    felt a side force whose coefficient swung with an amplitude of 0.10-0.15. The
    model's steady lift at that S is of that size for the default ball (0.160, within
    a factor 1.5 of the band); the calibrated mencke-2020 ball's lift, the default's
    x 1.76 at every S, is 0.282, beyond it (docs/validation.md)."""
    s = V.evidence_value("mizota-2013", "spin parameter")
    lo = V.evidence_value("mizota-2013", "amplitude of the side-force coefficient C_S (low")
    hi = V.evidence_value("mizota-2013", "amplitude of the side-force coefficient C_S (high")
    assert s == pytest.approx(0.11 * 2 * math.pi * 1.0 / 22.8, abs=0.001)  # 1 rev/s, 22.8 m/s
    assert lo / 1.5 <= default_ball().lift_coefficient(s) <= 1.5 * hi
    assert load_ball("mencke-2020").lift_coefficient(s) > 1.5 * hi


# --------------------------------------------------------------- rifle spin

def _side_acceleration(s, rifle_deg, speed=25.0, spin=60.0):
    a = math.radians(rifle_deg)
    w = spin * np.array([-math.sin(a), 0.0, math.cos(a)])
    ac = kernels.aero_constants(s.params())
    return kernels.acceleration_anchored(ac, -speed, 0.0, 0.0, *w, spin, 0.0, 0.0, -1)


def test_rifle_spin_adds_no_side_force_the_transverse_spin_sets_it():
    s = load("default")
    speed, spin = 25.0, 60.0
    for rifle in (0.0, 30.0, 45.0, 80.0):
        ax, ay, az, _, _ = _side_acceleration(s, rifle, speed, spin)
        transverse = spin * math.cos(math.radians(rifle))
        # the same flight with the rifle part taken away
        bx, by, bz, _, _ = kernels.acceleration_anchored(
            kernels.aero_constants(s.params()), -speed, 0.0, 0.0, 0.0, 0.0, transverse,
            transverse, 0.0, 0.0, -1)
        assert (ax, ay, az) == pytest.approx((bx, by, bz), rel=1e-12)


def test_the_45_degree_case_gets_the_transverse_laws_side_force():
    """The old S of the whole spin gave it 23 % less (docs/validation.md)."""
    s = load("default")
    b = s.ball_type
    _, ay0, _, _, _ = _side_acceleration(s, 0.0)
    _, ay45, _, _, _ = _side_acceleration(s, 45.0)
    c = math.cos(math.radians(45.0))
    # C_L(S c) / C_L(S) at the same speed: the transverse law
    assert abs(ay45 / ay0) == pytest.approx(b.lift_coefficient(0.11 * 60 * c / 25)
                                            / b.lift_coefficient(0.11 * 60 / 25), rel=1e-9)
    old = c  # S of the whole spin: C_L(S) times sin of the angle between spin and flight
    assert abs(ay45 / ay0) / old == pytest.approx(c ** -0.75, rel=1e-9)  # 1.297


def test_the_paper_keeps_its_own_S_with_rifle_spin():
    s = load("paper")
    _, ay0, _, _, _ = _side_acceleration(s, 0.0)
    _, ay45, _, _, _ = _side_acceleration(s, 45.0)
    assert ay45 / ay0 == pytest.approx(math.cos(math.radians(45.0)), rel=1e-12)


# --------------------------------------------------------------- ball types

def test_the_default_ball_is_goff_and_carres_published_fits():
    b = default_ball()
    for v in (8.0, 11.0, 12.19, 14.0, 20.0, 30.0):
        re = ref.FIT_RE_PER_MPS * v
        for s in (0.0, 0.05, 0.2, 0.5):
            assert ref.ball_cd(b, re, s) == pytest.approx(ref.measured_cd(re, s), abs=2e-6)
    assert b.lift_coefficient(0.3) == pytest.approx(0.385 * 0.3**0.25, rel=1e-12)


@pytest.mark.parametrize("name", shipped_balls())
def test_every_shipped_ball_is_a_ball(name):
    b = load_ball(name)
    assert b.source and b.description
    assert b.cd_supercritical < b.cd_subcritical
    # Asai et al. (2007): the crisis of soccer balls is complete at Re 2.2e5-3.3e5
    # (Asai & Seo 2013 up to the Jabulani's); 1.377 x the middle (docs/validation.md).
    assert 2.15e5 < 1.3774 * b.crisis_mid_reynolds < 3.35e5


def test_a_ball_picks_up_in_the_flight():
    s = load("default").replace(wall=None, keeper=None)
    kick = Kick.from_genes(np.array([17.0, -1, 0.0, 0.45, 0.0, 0, 0, 1]))  # a lob, no spin
    early = simulate(s.replace(ball_type=load_ball("roteiro")), kick, after_grass=False)
    late = simulate(s.replace(ball_type=load_ball("jabulani")), kick, after_grass=False)
    # At 17 m/s the Roteiro is through its drag crisis and the Jabulani not yet:
    # the Jabulani meets more drag and lands shorter.
    assert early.outcome == late.outcome == "ground"
    assert late.end_m[0] > early.end_m[0] + 1.0


def test_a_scenario_names_its_ball_and_round_trips():
    data = json.loads((ROOT / "assets/scenarios/default.json").read_text())
    data["ball"]["type"] = "jabulani"
    s = from_dict(data)
    assert s.ball_type == load_ball("jabulani")
    assert from_dict(s.to_json()).ball_type == s.ball_type
    coefficients = load_ball("mencke-2020").to_json()
    data["ball"]["type"] = coefficients
    assert from_dict(data).ball_type.cl_scale == coefficients["cl_scale"]


@pytest.mark.parametrize("bad, message", [
    ("no-such-ball", "no ball type named 'no-such-ball'"),
    ({"cd_subcritical": -1}, "field 'ball.type.cd_subcritical' must lie in"),
    ({**load_ball("brazuca").to_json(), "cl_scale": float("nan")}, "must be a finite number"),
    ({**load_ball("brazuca").to_json(), "cl_scael": 1}, "did you mean 'ball.type.cl_scale'"),
    ({**load_ball("brazuca").to_json(), "cd_supercritical": 0.9}, "a drag crisis lowers"),
])
def test_a_bad_ball_is_one_line_naming_it(bad, message):
    data = json.loads((ROOT / "assets/scenarios/default.json").read_text())
    data["ball"]["type"] = bad
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(")) as info:
        from_dict(data)
    assert "\n" not in str(info.value)
    with pytest.raises(BallError):
        ball_from_dict([1, 2])


# --------------------------------------------------------------- invariants

def _energy(s, f):
    v2 = (f.velocities_mps**2).sum(axis=1)
    return 0.5 * v2 + s.gravity_mps2 * f.positions_m[:, 2]


@pytest.mark.parametrize("scenario", ["default", "paper"])
def test_no_ball_gains_energy_without_wind(scenario):
    s = load(scenario).replace(wall=None, keeper=None)
    rng = np.random.default_rng(4)
    for _ in range(25):
        genes = np.concatenate([[rng.uniform(12, 35)], rng.normal(size=3) * [0.2, 0.3, 0.2]
                                + [-1, 0, 0.2], [rng.uniform(0, 80)], rng.normal(size=3)])
        # In the air: a bounce can turn topspin into pace (physics/core/bounce.py), which
        # this translational energy does not count (tests/test_bounce.py checks it).
        f = simulate(s, Kick.from_genes(genes), after_grass=False)
        e = _energy(s, f)
        assert np.all(np.diff(e) <= 1e-9 * e[0])


@pytest.mark.parametrize("scenario", ["default", "paper"])
def test_mirrored_spin_gives_a_mirrored_flight(scenario):
    """Mirror in the plane y = 0: v_y and the spin's x and z components change sign
    (spin is an axial vector)."""
    s = load(scenario)
    x, _, z = s.ball_position_m
    s = s.replace(wall=None, keeper=None, target_m=(0.0, 0.0, 1.0), ball_position_m=(x, 0.0, z))
    rng = np.random.default_rng(5)
    for _ in range(10):
        g = np.concatenate([[rng.uniform(15, 32)], [-1, rng.normal() * 0.2, 0.2],
                            [rng.uniform(10, 70)], rng.normal(size=3)])
        m = g.copy()
        m[2] = -g[2]
        m[5], m[7] = -g[5], -g[7]
        a, b = simulate(s, Kick.from_genes(g)), simulate(s, Kick.from_genes(m))
        assert a.outcome == b.outcome
        assert b.end_m == pytest.approx(a.end_m * [1, -1, 1], abs=1e-9)


# --------------------------------------------------------------- calibration

def _kicks(scenario, truth, observe="cross"):
    """Measured kicks observed as they fly with a known ball."""
    terms = [LaunchTerms(24.0, 14.0, 8.0, 500.0, 90.0), LaunchTerms(27.0, 11.0, -6.0, 560.0, -90.0),
             LaunchTerms(22.0, 17.0, 3.0, 300.0, 60.0), LaunchTerms(26.0, 12.0, 0.0, 0.0, 0.0)]
    blank = [MeasuredKick(0, f"k{i}", t, Observed((0.0, 1.0))) for i, t in enumerate(terms)]
    if observe == "land":
        blank = [MeasuredKick(0, k.label, k.terms, Observed(None, (0.0, 0.0), 1.0))
                 for k in blank]
    seen = predict(scenario, truth, blank)
    out = []
    for k, m in zip(blank, seen, strict=True):
        if observe == "cross":
            obs = Observed((m["cross_y_m"], m["cross_z_m"]), None, m["flight_time_s"])
        else:
            obs = Observed(None, (m["land_x_m"], m["land_y_m"]), m["flight_time_s"])
        out.append(MeasuredKick(0, k.label, k.terms, obs))
    return out


@pytest.mark.parametrize("observe", ["cross", "land"])
def test_the_calibration_recovers_a_known_ball(observe):
    s = load("default")
    truth = default_ball().scaled(1.2, 0.7)
    fit = fit_ball(s, _kicks(s, truth, observe))
    assert fit.drag == pytest.approx(1.2, rel=0.01)
    assert fit.lift == pytest.approx(0.7, rel=0.01)
    assert fit.rms_position_m < 0.01
    assert fit.ball.calibration["kicks"] == 4
    assert load("default").replace(ball_type=fit.ball).ball_type.cl_scale == pytest.approx(
        0.7 * default_ball().cl_scale, rel=0.01)


def test_a_calibration_from_too_few_kicks_or_no_spin_says_so():
    s = load("default")
    kicks = _kicks(s, default_ball())
    with pytest.raises(BallFitError, match="at least 2"):
        fit_ball(s, kicks[:1])
    no_spin = [MeasuredKick(0, k.label, LaunchTerms(k.terms.speed_mps, k.terms.launch_deg,
                                                    k.terms.azimuth_deg, 0.0, 0.0), k.observed)
               for k in kicks]
    with pytest.raises(BallFitError, match="cannot tell drag from lift|edge of its range"):
        fit_ball(s, no_spin)
    with pytest.raises(BallFitError, match="measured model"):
        fit_ball(load("paper"), kicks)


def test_observations_out_of_range_are_refused_and_the_good_rows_load():
    text = ("speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,cross_y_m,cross_z_m,"
            "land_x_m,land_y_m,flight_time_s\n"
            "25,12,5,500,90,-2.0,1.5,,,0.9\n"
            "25,12,5,500,90,-2.0,40,,,\n"
            "25,12,5,500,90,-2.0,,,,\n"
            "25,12,5,500,90,1,1,5,5,\n"
            "25,12,5,500,90,,,,,12\n")
    session = read_csv(text)
    assert len(session.kicks) == 1 and session.kicks[0].observed.flight_time_s == 0.9
    messages = [m for _, m in session.errors]
    assert "'cross_z_m' must lie in [0, 30] m" in messages[0]
    assert "go together" in messages[1]
    assert "not both" in messages[2]
    assert "'flight_time_s' must lie in" in messages[3]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)


def test_calibrate_ball_from_the_cli_writes_a_ball_the_commands_fly(tmp_path):
    out = tmp_path / "our-ball.json"
    r = run_cli("session", "assets/validation/mencke2020_session.csv", "--scenario",
                "assets/validation/mencke2020_scenario.json", "--calibrate-ball", str(out))
    assert r.returncode == 0, r.stderr
    assert "lift  x 1.7" in r.stdout
    ball = load_ball(str(out))
    assert ball.calibration["lift_multiplier"] == pytest.approx(
        load_ball("mencke-2020").calibration["lift_multiplier"], rel=1e-6)
    r = run_cli("simulate", "--kick", "25,-1,0.1,0.2,60,0,0,1", "--ball", str(out), "--json",
                "--trajectory")
    assert r.returncode == 0, r.stderr
    traj = json.loads(r.stdout)["trajectory"]
    assert len(traj["t_s"]) == len(traj["x_m"]) > 10 and traj["t_s"][0] == 0.0


def test_bad_balls_and_fits_on_the_cli_are_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**load_ball("brazuca").to_json(), "cd_spin_scale": -0.4}))
    one = tmp_path / "one.csv"
    one.write_text("speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,cross_y_m,cross_z_m\n"
                   "25,12,5,500,90,-2.0,1.5\n25,12,5,500,90,,\n")
    out = tmp_path / "never.json"
    for args, needle in (
        (("simulate", "--kick", "25,-1,0,0.2,60,0,0,1", "--ball", "wilson"), "no ball type"),
        (("simulate", "--kick", "25,-1,0,0.2,60,0,0,1", "--ball", str(bad)), "cd_spin_scale"),
        (("session", str(one), "--calibrate-ball", str(out)), "at least 2"),
    ):
        r = run_cli(*args)
        assert r.returncode == 2, (args, r.stdout, r.stderr)
        assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()
