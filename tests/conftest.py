"""Test-wide settings: the squad database and the opening kicks' cache
(app/gui/opening.py) of every app, CLI and server a test starts live in a temporary
folder, never in the user's data and cache folders (docs/squad.md, docs/app.md)."""

import atexit
import os
import shutil
import tempfile

import pytest

_DATA_DIR = tempfile.mkdtemp(prefix="freekick-tests-")
os.environ["FREEKICK_DATA"] = os.path.join(_DATA_DIR, "squad.db")
os.environ["FREEKICK_CACHE"] = os.path.join(_DATA_DIR, "cache")
atexit.register(shutil.rmtree, _DATA_DIR, ignore_errors=True)



@pytest.fixture(scope="module")
def built_app():
    """The app built on a server of its own, its worker not started: its panels,
    filters and view as a coach's screen meets them, for tests that read them."""
    import viser

    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = build_app(server, "default", start=False)
    yield app
    server.stop()


# The quick tier (`python -m pytest -m quick`, README): every test but those of the
# files below and the browser's. They are the suite's slow end: the wheel built and
# installed, the fuzzing, headless Chromium, and the apps driven end to end for
# minutes; their share of the full suite was measured with `--durations=0`
# (docs/app.md, *Tests*).
SLOW_FILES = frozenset({
    "test_packaging.py", "test_fuzz.py", "test_squad_app.py", "test_atlas_app.py",
    "test_inputs_app.py", "test_demo.py", "test_access_code.py", "test_quiet_server.py",
    "test_hardening.py", "test_measure_app.py", "test_ball_app.py",
})


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name not in SLOW_FILES and item.get_closest_marker("browser") is None:
            item.add_marker(pytest.mark.quick)
