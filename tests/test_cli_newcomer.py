"""Issue 29, item 8: what a newcomer trips on at the command line. Arguments a command
reads first are checked before the model is loaded (so a missing file or a bad --kick is
answered at once, by a process that never imports numba); a missing package is one line,
not two tracebacks; a binary file given to `session` is said to be one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROBE = """
import sys
{block}
from app.cli.main import main
rc = main({argv!r})
print("RESULT", rc, "numba" in sys.modules, "physics.scenario" in sys.modules, flush=True)
"""


def probe(argv, block=""):
    out = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv, block=block)],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    result = [line for line in out.stdout.splitlines() if line.startswith("RESULT")]
    assert result, out.stderr
    _, rc, numba, model = result[0].split()
    return int(rc), numba == "True", model == "True", out.stderr


@pytest.mark.parametrize("argv, words", [
    (["session", "nowhere.csv"], "cannot read session file 'nowhere.csv'"),
    (["solve", "--scenario", "nowhere.json"], "no scenario named 'nowhere.json'"),
    (["solve", "--player", "nobody"], "no player profile named 'nobody'"),
    (["robustness", "--player", "nobody", "--kick", "25,-1,-0.12,0.16,60,0,0,1"],
     "no player profile named 'nobody'"),
    (["simulate", "--kick", "1,2"], "--kick needs 8 comma-separated numbers"),
    (["simulate", "--kick", "25,-1,-0.12,0.16,nan,0,0,1"], "--kick must be finite"),
])
def test_bad_arguments_are_answered_before_the_model_loads(argv, words):
    rc, numba, model, err = probe(argv)
    assert rc == 2 and words in err and len(err.strip().splitlines()) == 1, err
    assert not numba and not model  # nothing of the model was imported to say it


def test_a_good_scenario_path_and_a_squad_name_pass_the_check(tmp_path):
    from app.cli.common import precheck
    from app.cli.main import build_parser

    path = tmp_path / "mine.json"
    path.write_text("{}")
    precheck(build_parser().parse_args(["solve", "--scenario", str(path)]))  # a file: later
    precheck(build_parser().parse_args(["solve", "--player", "Sam", "--data", "x.db"]))


def test_a_missing_package_is_one_line():
    # numba missing, as in an install that failed half way: the handler used to import
    # physics to sort the error and raised a second traceback.
    rc, _, _, err = probe(["solve"], block="sys.modules['numba'] = None")
    assert rc == 1 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "the package 'numba' is not installed" in err


def test_a_binary_file_given_to_session_is_said_to_be_one():
    shot = ROOT / "docs" / "screenshot.png"
    out = subprocess.run([sys.executable, "-m", "app.cli", "session", str(shot)], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "is not a text CSV (byte 0x89 at position 0 is not UTF-8 text)" in out.stderr
    assert "codec" not in out.stderr
