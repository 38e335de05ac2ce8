"""The wheel works from any folder: built from a copy of the source tree (so the
checkout is not written to), installed into a fresh venv, and run from a folder
outside any checkout. `.ci/wheel` does the same on the checkout itself with a full
`freekick solve --json` (the solve's first compile takes 1-2 minutes, too long here);
this test flies one kick instead."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ("scenarios", "balls", "keepers", "players")


def run(cmd: list[str], cwd: Path, timeout_s: float = 300) -> subprocess.CompletedProcess:
    # Without PYTHONPATH: a checkout on it would be imported instead of the wheel.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout_s,
                       env=env)
    assert r.returncode == 0, f"{cmd[:3]}: {r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    return r


def make_venv(where: Path, cwd: Path) -> None:
    """A fresh venv that sees this interpreter's packages (numba, viser and the rest
    are not downloaded again), whether this interpreter is the system's or itself a
    venv's: `venv --system-site-packages` would see the *base* interpreter's, which in
    a newcomer's venv has no numba (issue 29). A .pth line per site folder of this
    interpreter puts them after the new venv's own, so the wheel installed there wins;
    their own .pth files (an editable freekick among them) are not run."""
    import site
    import sysconfig

    run([sys.executable, "-m", "venv", str(where)], cwd)
    purelib = Path(run([str(where / "bin" / "python"), "-c",
                        "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                       cwd).stdout.strip())
    ours = [*site.getsitepackages(), sysconfig.get_paths()["purelib"],
            *(p for p in sys.path if Path(p).name in ("site-packages", "dist-packages"))]
    if site.ENABLE_USER_SITE:
        ours.append(site.getusersitepackages())
    folders = [p for p in dict.fromkeys(ours) if Path(p).is_dir()]
    (purelib / "zz_parent_site.pth").write_text("\n".join(folders) + "\n")


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    pytest.importorskip("build")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("app", "physics", "assets"):
        shutil.copytree(ROOT / name, src / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    # python -m build as a user runs it: an isolated build (pyproject.toml's setuptools
    # from the package index), the sdist first and the wheel from the sdist.
    run([sys.executable, "-m", "build", "--outdir", str(tmp / "dist"), str(src)], tmp)
    assert sorted(p.suffix for p in (tmp / "dist").iterdir()) == [".gz", ".whl"]
    make_venv(tmp / "venv", tmp)
    wheel = next((tmp / "dist").glob("freekick-*.whl"))
    run([str(tmp / "venv" / "bin" / "pip"), "install", "-q", "--no-deps", "--force-reinstall",
         str(wheel)], tmp)
    shutil.rmtree(src)  # nothing may be read from the copy any more
    (tmp / "elsewhere").mkdir()
    return tmp / "venv"


def test_the_wheel_ships_its_data_and_runs_from_another_folder(venv):
    elsewhere = venv.parent / "elsewhere"
    probe = ("import json, physics, physics.files as f\n"
             "from physics import ball, keeper, player, scenario\n"
             "print(json.dumps({'physics': physics.__file__, 'assets': str(f.ASSETS_DIR),\n"
             "  'scenarios': f.shipped(scenario.SCENARIOS_DIR),\n"
             "  'balls': f.shipped(ball.BALLS_DIR),\n"
             "  'keepers': f.shipped(keeper.KEEPERS_DIR),\n"
             "  'players': f.shipped(player.PLAYERS_DIR)}))\n")
    found = json.loads(run([str(venv / "bin" / "python"), "-c", probe], elsewhere).stdout)
    assert found["physics"].startswith(str(venv)), found["physics"]
    assert found["assets"].startswith(str(venv)), found["assets"]
    for kind in SHIPPED:
        assert found[kind] == sorted(p.stem for p in (ROOT / "assets" / kind).glob("*.json"))
    version = run([str(venv / "bin" / "freekick"), "--version"], elsewhere).stdout
    from physics import __version__

    assert version.strip() == f"freekick {__version__}"


def test_the_installed_command_flies_a_kick(venv):
    """The wheel's `freekick simulate` lands the kick where this checkout's model does."""
    from physics.flight import simulate
    from physics.kick import Kick
    from physics.scenario import load

    kick = "25,-1,-0.12,0.16,60,0,0,1"
    r = run([str(venv / "bin" / "freekick"), "simulate", "--scenario", "default", "--kick",
             kick, "--json"], venv.parent / "elsewhere")
    out = json.loads(r.stdout)
    here = simulate(load("default"), Kick.from_genes([float(v) for v in kick.split(",")]))
    assert out["outcome"] == here.outcome
    assert out["end_m"] == pytest.approx(here.end_m.tolist(), abs=1e-9)
