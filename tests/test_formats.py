"""Issue 21: one file format per idea. The session CSV that the app and `freekick
session --export-csv` write reads back as it was, every column; the kick CSV, the
session CSV and atlas.csv share one naming scheme and one rounding; atlas.csv holds
the kick and its spot in analysts' coordinates (physics/pitch.py)."""

from __future__ import annotations

import csv
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from physics import pitch
from physics.coaching import atlas, formats
from physics.coaching.export import SESSION_COLUMNS, session_csv
from physics.coaching.session import fly_session, read_csv
from physics.kick import Kick
from physics.scenario import load
from physics.solvers import solve

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "assets" / "sessions" / "example.csv"
DEFAULT = load("default")
# Every column a session holds: the example's kicks, a kick given by its contact point,
# and kicks with an observed crossing, landing and flight time.
EXTRA = [
    "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,rifle_deg,contact_left_cm,"
    "contact_up_cm,cross_y_m,cross_z_m,land_x_m,land_y_m,flight_time_s",
    "by contact,25.4,14.2,-2.1,,,,-2.5,1.0,,,,,",
    "seen crossing,27.12,16.3,-6.4,620,150,1.5,,,-2.412,1.873,,,0.912",
    "seen landing,15.01,42.8,0,0,0,0,,,,,-1.422,0.3,",
    "=SUM(A1),24,15,-3,500,120,,,,,,,,",
]


def rows(text: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(text)))


@pytest.fixture(scope="module")
def session_text(tmp_path_factory) -> str:
    """The example session with the extra kicks, in one file."""
    example = EXAMPLE.read_text().strip().splitlines()
    header = EXTRA[0].split(",")
    lines = [EXTRA[0]]
    for row in csv.DictReader(io.StringIO("\n".join(example))):
        lines.append(",".join(row.get(h, "") for h in header))
    return "\n".join(lines + EXTRA[1:]) + "\n"


def test_the_exported_session_reads_back_unchanged_every_column(session_text):
    optimum = solve(DEFAULT, "default", seed=0).kick
    first = read_csv(session_text)
    assert not first.errors
    a = session_csv(fly_session(DEFAULT, first, optimum))
    back = read_csv(a)  # what `freekick session` and the app's upload both call
    assert not back.errors and len(back.kicks) == len(first.kicks) == 16
    b = session_csv(fly_session(DEFAULT, back, optimum))
    assert b == a
    table = rows(a)
    assert tuple(table[0]) == SESSION_COLUMNS
    # Every column is carried: the measured ones as given, the observed ones too.
    seen = next(r for r in table if r["label"] == "seen crossing")
    assert (seen["cross_y_m"], seen["cross_z_m"], seen["flight_time_s"]) == (
        "-2.412", "1.873", "0.912")
    assert seen["rifle_deg"] == "1.5" and seen["land_x_m"] == ""
    landing = next(r for r in table if r["label"] == "seen landing")
    assert (landing["land_x_m"], landing["land_y_m"]) == ("-1.422", "0.3")
    contact = next(r for r in table if r["label"] == "by contact")
    assert (contact["contact_left_cm"], contact["contact_up_cm"]) == ("-2.5", "1.0")
    assert contact["spin_rpm"].isdigit() and int(contact["spin_rpm"]) > 100
    # A formula in a label stays text, and stays the same text read back.
    assert table[-1]["label"] == "'=SUM(A1)"
    # The lines are the first file's, kept through the export.
    assert [r["line"] for r in table] == [str(n) for n in range(2, 18)]
    for kick, row in zip(back.kicks, table, strict=True):
        assert kick.terms.speed_mps == float(row["speed_mps"])
        assert kick.terms.axis_tilt_deg == float(row["axis_tilt_deg"])


def test_the_cli_reads_its_own_export_back(session_text, tmp_path):
    src = tmp_path / "session.csv"
    src.write_text(session_text)

    def export(path: Path, out: Path) -> str:
        r = subprocess.run([sys.executable, "-m", "app.cli", "session", str(path),
                            "--export-csv", str(out)], capture_output=True, text=True,
                           cwd=ROOT, timeout=600)
        assert r.returncode == 0, r.stderr
        return out.read_text()

    a = export(src, tmp_path / "a.csv")
    assert export(tmp_path / "a.csv", tmp_path / "b.csv") == a


def test_one_rounding_by_unit_suffix():
    assert formats.rounded("speed_kmh", 101.26) == 101.3
    assert formats.rounded("speed_mps", 28.456) == 28.46
    assert formats.rounded("spin_rpm", 593.6) == 594 and isinstance(
        formats.rounded("spin_rpm", 593.6), int)
    assert formats.rounded("axis_tilt_deg", -0.04) == 0.0
    assert str(formats.rounded("axis_tilt_deg", -0.04)) == "0.0"
    assert formats.rounded("end_x_m", 1.23456) == 1.235
    assert formats.rounded("miss_cm", 12.345) == 12.3
    assert formats.rounded("flight_time_s", 0.91249) == 0.912
    assert formats.rounded("p_goal", 0.12345) == 0.123
    assert formats.rounded("share_wall", 0.5556) == 0.556
    assert formats.rounded("outcome", "goal") == "goal"


def atlas_rows() -> list[dict]:
    kick = [25.0, -1.0, -0.12, 0.16, 60.0, 0.0, 0.0, 1.0]
    out = []
    for x, y in ((20.0, -1.0), (20.0, 1.0), (21.0, 0.0)):
        out.append({"x_m": x, "y_m": y, "p_goal": 0.123456, "ci95_lo": 0.1, "ci95_hi": 0.15,
                    **{f"share_{c}": 0.0 for c in atlas.CATEGORIES},
                    "speed_kmh": 101.234, "launch_deg": 15.04, "azimuth_deg": -2.26,
                    "spin_rpm": 512.4, "tilt_deg": 91.26, "cross_y_m": -2.91234,
                    "cross_z_m": 1.98765, "outcome": "goal", "warm": False,
                    "seconds": 0.1, "kick": kick})
    return out


def test_atlas_csv_takes_the_scheme_and_holds_the_kick():
    table = rows(atlas.table_csv(atlas_rows()))
    first = table[0]
    assert list(first)[:5] == ["x_m", "y_m", "p_goal", "p_goal_ci95_lo", "p_goal_ci95_hi"]
    assert "axis_tilt_deg" in first and "tilt_deg" not in first
    assert (first["speed_kmh"], first["spin_rpm"], first["axis_tilt_deg"]) == (
        "101.2", "512", "91.3")
    assert (first["p_goal"], first["cross_y_m"]) == ("0.123", "-2.912")
    # The kick itself, as --kick takes it, to the last bit.
    genes = [float(v) for v in first["kick"].split(",")]
    assert genes == atlas_rows()[0]["kick"]
    Kick.from_genes(genes)  # a kick the model takes


def test_atlas_csv_in_analysts_coordinates():
    by = {c: rows(atlas.table_csv(atlas_rows(), c)) for c in pitch.COORDS}
    assert list(by["statsbomb"][0])[:2] == ["statsbomb_x", "statsbomb_y"]
    assert list(by["opta"][0])[:2] == ["opta_x", "opta_y"]
    assert list(by["uefa"][0])[:2] == ["uefa_x_m", "uefa_y_m"]
    # 20 m out, 1 m to the kicker's left (y = -1): StatsBomb's y = 0 is his left touchline,
    # and its unit the yard.
    sb = by["statsbomb"][0]
    assert float(sb["statsbomb_x"]) == pytest.approx(120 - 20 / 0.9144, abs=1e-3)
    assert float(sb["statsbomb_y"]) == pytest.approx(40 - 1 / 0.9144, abs=1e-3)
    op = by["opta"][0]
    assert float(op["opta_x"]) == pytest.approx(100 - 20 * 100 / 105, abs=1e-3)
    assert float(op["opta_y"]) == pytest.approx(100 - 33 * 100 / 68, abs=1e-3)
    ue = by["uefa"][0]
    assert (float(ue["uefa_x_m"]), float(ue["uefa_y_m"])) == (85.0, 35.0)
    # The rest of the row does not depend on the coordinates.
    assert [list(r.values())[2:] for r in by["opta"]] == [list(r.values())[2:]
                                                          for r in by["metres"]]


def test_the_converter_inverts_and_keeps_the_sides():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 52.5, 50)
    y = rng.uniform(-34, 34, 50)
    for coords in pitch.COORDS:
        a, b = pitch.from_metres(x, y, coords)
        back = pitch.to_metres(a, b, coords)
        assert np.allclose(back[0], x) and np.allclose(back[1], y)
    # The penalty spot and the goal's centre, in every convention.
    assert pitch.from_metres(11.0, 0.0, "statsbomb") == pytest.approx((120 - 11 / 0.9144,
                                                                        40.0))
    assert pitch.from_metres(0.0, 0.0, "opta") == pytest.approx((100.0, 50.0))
    # Further to the kicker's right: larger y on StatsBomb's grid, smaller on Opta's.
    assert pitch.from_metres(20, 5, "statsbomb")[1] > pitch.from_metres(20, -5, "statsbomb")[1]
    assert pitch.from_metres(20, 5, "opta")[1] < pitch.from_metres(20, -5, "opta")[1]
    with pytest.raises(ValueError, match="unknown coordinates"):
        pitch.from_metres(1, 1, "wyscout")


def test_statsbomb_coordinates_are_those_the_shipped_shots_came_from():
    """assets/realism's shots were StatsBomb locations (to 0.1 yard) times 0.9144 (their
    README): converted back, every one lies on StatsBomb's 0.1-unit grid again, as it
    would not had a unit been 105/120 m (a third of them would)."""
    from physics.realism.data import league_shots

    shots = league_shots()
    a, b = pitch.from_metres(shots.distance_m, shots.lateral_m, "statsbomb")
    for units in (a, b):
        assert (np.abs(10 * units - np.round(10 * units)) < 0.15).all()
    stretched = 120 - shots.distance_m * 120 / 105
    assert (np.abs(10 * stretched - np.round(10 * stretched)) < 0.15).mean() < 0.5
    assert ((a > 0) & (a < 120)).all() and ((b > 0) & (b < 80)).all()
