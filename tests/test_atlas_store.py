"""Issue 22: the atlas's store on a failing machine. A line torn by a kill
mid-write no longer swallows the next run's first row; the torn spot is computed
again and the finished atlas holds every spot; a full or read-only output folder
is one line and exit 2, with no `.part` file left. The solver is replaced by a
stand-in (each spot's row from its place), so these run in seconds; the real
solve is tests/test_atlas.py's. Everything is written under tmp_path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from disks import FullDisk, mount_tmpfs, remount_read_only, unmount

from app.cli import main
from physics.coaching import atlas
from physics.player import load_player
from physics.scenario import load

REGION = (20.0, 22.0, -1.0, 1.0)  # 3 x 3 spots, 1 m apart
SETTINGS = atlas.Settings("academy", "elite", "default", REGION, 1.0, 0)
CLI = ["atlas", "--player", "academy", "--region", "20,22,-1,1", "--spacing", "1",
       "--workers", "0"]


def fake_row(spot: tuple[float, float]) -> dict:
    return {"x_m": spot[0], "y_m": spot[1], "p_goal": 0.1 + spot[0] / 100,
            "ci95_lo": 0.0, "ci95_hi": 0.5,
            **{f"share_{c}": 0.0 for c in atlas.CATEGORIES},
            "speed_kmh": 100.0, "launch_deg": 15.0, "azimuth_deg": 0.0, "spin_rpm": 500.0,
            "tilt_deg": 90.0, "cross_y_m": 0.0, "cross_z_m": 2.0, "outcome": "goal",
            "warm": False, "seconds": 0.0, "kick": [1.0] * 8}


@pytest.fixture
def solved(monkeypatch) -> list[tuple[float, float]]:
    """The spots the stand-in solver was asked for, in order."""
    asked: list[tuple[float, float]] = []

    def solve_block(base, player, spots, seed, one_thread=False):
        asked.extend(spots)
        return [fake_row(s) for s in spots]

    monkeypatch.setattr(atlas, "solve_block", solve_block)
    return asked


@pytest.fixture
def tmpfs(tmp_path):
    where = tmp_path / "disk"
    if not mount_tmpfs(where):
        pytest.skip("cannot mount a tmpfs here (needs root)")
    yield where
    unmount(where)


def lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def test_an_append_after_a_torn_line_starts_a_line_of_its_own(tmp_path):
    store = atlas.Store(tmp_path, SETTINGS)
    spots = atlas.grid(REGION, 1.0)
    store.append([fake_row(s) for s in spots[:3]])
    with open(store.spots_path, "a") as f:  # killed mid-write: half of spot 4's line
        f.write(json.dumps(fake_row(spots[3]))[:40])
    store.append([fake_row(s) for s in spots[4:6]])
    done = store.done()
    assert sorted(done) == sorted(atlas.spot_key(s) for s in spots[:3] + spots[4:6])
    assert len(lines(store.spots_path)) == 6  # the torn line stays alone, and is dropped


def test_a_torn_spot_is_computed_again_and_the_atlas_is_complete(tmp_path, solved):
    spots = atlas.grid(REGION, 1.0)
    store = atlas.Store(tmp_path, SETTINGS)
    store.append([fake_row(s) for s in spots[:4]])
    with open(store.spots_path, "a") as f:
        f.write(json.dumps(fake_row(spots[4]))[:50])
    rows = atlas.run(load("default"), load_player("academy"), SETTINGS, atlas.Store(
        tmp_path, SETTINGS))
    assert spots[4] in solved and spots[0] not in solved  # the torn spot, not the whole ones
    assert len(rows) == 9
    assert len(atlas.read_spots(store.spots_path)) == 9  # the file holds what it says
    assert json.loads((tmp_path / "settings.json").read_text())["complete"] is True
    assert len(lines(tmp_path / "atlas.csv")) == 10
    settings, saved = atlas.load_saved(tmp_path)  # what the Atlas panel loads
    assert len(saved) == 9


def test_a_read_only_output_folder_is_one_line_and_exit_2(tmpfs, solved, capsys):
    (tmpfs / "atlas").mkdir()  # the folder is there; its disk is read-only
    remount_read_only(tmpfs)
    code = main([*CLI, "--out", str(tmpfs / "atlas")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "read-only" in err, err
    assert "cannot write settings.json" in err and "OSError" not in err
    assert list((tmpfs / "atlas").iterdir()) == []


def test_a_disk_full_at_the_heat_map_is_one_line_and_leaves_no_part_file(
        tmpfs, solved, monkeypatch, capsys):
    out = tmpfs / "atlas"
    real = atlas.heat_map_png

    def fill_then_draw(rows, settings):
        png = real(rows, settings)
        FullDisk("tmpfs", tmpfs).fill()  # the disk fills as the picture is saved
        return png + b"\0" * 600_000

    monkeypatch.setattr(atlas, "heat_map_png", fill_then_draw)
    code = main([*CLI, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert "cannot write atlas.png: the disk is full" in err, err
    assert sorted(p.name for p in out.iterdir()) == ["atlas.csv", "settings.json",
                                                     "spots.jsonl"]  # no .part
    assert len(atlas.read_spots(out / "spots.jsonl")) == 9  # the work is kept
    assert json.loads((out / "settings.json").read_text())["complete"] is False
    (tmpfs / "filler").unlink()
    monkeypatch.setattr(atlas, "heat_map_png", real)
    n = len(solved)
    assert main([*CLI, "--out", str(out)]) == 0  # with room, the rerun only finishes
    assert len(solved) == n and (out / "atlas.png").exists()


def test_a_full_disk_while_spots_land_is_one_line(tmpfs, monkeypatch, capsys):
    calls = []

    def solve_block(base, player, spots, seed, one_thread=False):
        calls.append(spots)
        if len(calls) == 2:
            FullDisk("tmpfs", tmpfs).fill()
        return [{**fake_row(s), "pad": "x" * 5000} for s in spots]  # more than a page

    monkeypatch.setattr(atlas, "solve_block", solve_block)
    out = tmpfs / "atlas"
    code = main([*CLI, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "cannot write spots.jsonl: the disk is full" in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert not any(p.name.endswith(".part") for p in out.iterdir())
    assert len(atlas.read_spots(out / "spots.jsonl")) == len(calls[0])  # the first block
