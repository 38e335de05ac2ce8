"""Property-based fuzzing (issue 10): scenario files, player profiles, kicks, session
CSVs, command lines and GUI messages, malformed and extreme. Each input either is
refused with the format's own one-line error, or gives a valid result: finite
numbers, a known outcome, in a few seconds. Never another exception.

The example budget is fixed for CI (FUZZ_EXAMPLES below, a couple of minutes in
all on two cores) and derandomised, so a CI run is repeatable; set
FREEKICK_FUZZ_EXAMPLES=2000 (say) for a longer, random search locally."""

from __future__ import annotations

import copy
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import viser
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.configuration import set_hypothesis_home_dir
from viser import _messages

from app.cli import main
from app.cli.common import UsageError
from app.web.rate import RateLimit
from physics import limits, schema
from physics.coaching.session import SessionError, fly_session, read_csv
from physics.flight import simulate
from physics.kick import Kick, KickError
from physics.player import PlayerError
from physics.player import from_dict as player_from_dict
from physics.scenario import ScenarioError, from_dict, load
from physics.schema import finite

ROOT = Path(__file__).resolve().parent.parent
LOCAL = os.environ.get("FREEKICK_FUZZ_EXAMPLES")
FUZZ_EXAMPLES = int(LOCAL) if LOCAL else 300
SECONDS_PER_EXAMPLE = 5.0  # "never a run over a few seconds"
OUTCOMES = {"goal", "wall", "ground", "over", "wide", "short", "net", "timeout", "saved"}

# Hypothesis keeps failing examples' patches under .hypothesis/: in a temporary
# folder instead, so even a failing run leaves the checkout clean.
set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "freekick-hypothesis")
fuzz = settings(max_examples=FUZZ_EXAMPLES, deadline=None, derandomize=LOCAL is None,
                database=None,  # no .hypothesis/ folder: a test run leaves the checkout clean
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])

SCENARIOS = {name: json.loads((ROOT / "assets" / "scenarios" / f"{name}.json").read_text())
             for name in ("default", "paper")}
PLAYER = json.loads((ROOT / "assets" / "players" / "academy.json").read_text())
BALL = json.loads((ROOT / "assets" / "balls" / "match-modern.json").read_text())

# Numbers an attacker tries first, and some a typo gives.
EXTREMES = [0, -0.0, 1, -1, 0.5, 1e-300, -1e-300, 1e308, -1e308, 1e6, -1e6, 10**400,
            10**20, 2**63, float("nan"), float("inf"), -float("inf"), 24.0, 1000, 1e9]
scalars = st.one_of(
    st.sampled_from(EXTREMES),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.booleans(), st.none(),
    st.text(max_size=12),
    st.sampled_from(["paper", "measured", "rk4", "euler", "point", "sphere", "none", "", "NaN"]),
)
json_values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=8)


def leaf_paths(node, prefix=()):
    """Every path into a JSON document (objects and lists), leaves and blocks."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += leaf_paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += leaf_paths(v, (*prefix, i))
    return out


@st.composite
def mutated(draw, base: dict, keys: tuple[str, ...]):
    """A copy of base with a few edits: a value replaced, a key deleted or misspelt,
    an unknown key added."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        paths = leaf_paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        action = draw(st.sampled_from(["perturb", "perturb", "perturb", "replace", "replace",
                                       "delete", "rename", "add"]))
        value = parent[key]
        if action == "perturb" and isinstance(value, (int, float)) \
                and not isinstance(value, bool) and finite(value) and abs(value) < 1e300:
            # A plausible edit: most stay valid, so flights get fuzzed as well as errors.
            parent[key] = value * draw(st.sampled_from([0.5, 0.9, 0.99, 1.01, 1.1, 2.0, -1.0]))
        elif action in ("replace", "perturb"):
            parent[key] = draw(json_values)
        elif action == "delete" and isinstance(parent, dict):
            del parent[key]
        elif action == "rename" and isinstance(parent, dict):
            parent[str(key) + draw(st.sampled_from(["s", "_", "x"]))] = parent.pop(key)
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from([*keys, "extra", "spin_decay", "Aero"]))] = \
                draw(json_values)
    return data


def assert_flight_is_valid(flight) -> None:
    assert flight.outcome in OUTCOMES
    assert np.all(np.isfinite(flight.end_m)) and math.isfinite(flight.cost)
    assert math.isfinite(flight.t_s) and flight.t_s >= 0
    assert np.all(np.isfinite(flight.positions_m))


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    assert time.perf_counter() - t0 < SECONDS_PER_EXAMPLE, "too slow"
    return out


# --------------------------------------------------------------------------- scenarios


@fuzz
@given(st.sampled_from(sorted(SCENARIOS)).flatmap(
    lambda name: mutated(SCENARIOS[name], tuple(SCENARIOS[name]))))
def test_scenario_files_are_refused_in_one_line_or_fly(data):
    try:
        s = from_dict(data)
    except ScenarioError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 400
        event("refused")
        return
    event("flown")
    b = s.search.bounds()
    kick = Kick.from_genes(b.mean(axis=1) + np.array([0, -0.1, 0, 0, 0, 0, 0, 0.1]))
    assert_flight_is_valid(timed(lambda: simulate(s, kick)))


@fuzz
@given(st.one_of(st.text(max_size=200), st.binary(max_size=200).map(
    lambda b: b.decode("latin-1")), json_values.map(json.dumps),
    st.integers(0, 200).map(lambda n: "[" * n + "]" * n),
    st.integers(0, 200).map(lambda n: '{"a":' * n + "1" + "}" * n)))
def test_any_text_as_a_scenario_file(text):
    try:
        data = schema.parse_json(text, "scenario file", ScenarioError)
        from_dict(data)
    except ScenarioError as exc:
        assert "\n" not in str(exc)


@fuzz
@given(mutated(PLAYER, tuple(PLAYER)))
def test_player_profiles_are_refused_in_one_line_or_bound_the_search(data):
    try:
        p = player_from_dict(data)
    except PlayerError as exc:
        assert "\n" not in str(exc)
        return
    s = p.for_scenario(load("default"))
    assert np.all(np.isfinite(s.search.bounds()))


# --------------------------------------------------------------------------- kicks


gene = st.one_of(st.sampled_from(EXTREMES[:14] + [float("nan"), float("inf")]),
                 st.floats(-200, 200, allow_nan=False))


@fuzz
@given(st.one_of(
    st.lists(gene, min_size=8, max_size=8).map(lambda g: ",".join(repr(x) for x in g)),
    st.lists(gene, min_size=0, max_size=10).map(lambda g: ",".join(str(x) for x in g)),
    st.text(max_size=60)))
def test_any_kick_is_refused_in_one_line_or_flies(text):
    from app.cli.common import parse_kick

    try:
        kick = parse_kick(text)
    except (UsageError, KickError) as exc:
        assert "\n" not in str(exc)
        return
    assert_flight_is_valid(timed(lambda: simulate(load("default"), kick)))


# --------------------------------------------------------------------------- balls


@fuzz
@given(mutated(BALL, tuple(BALL)))
def test_ball_files_are_refused_in_one_line_or_fly(data):
    from physics.ball import BallError, ball_from_dict

    try:
        ball = ball_from_dict(data)
    except BallError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 400
        event("refused")
        return
    event("flown")
    s = load("default").replace(ball_type=ball)
    kick = Kick.from_genes(np.array([27.0, -1, 0.05, 0.2, 50.0, 0, 0.3, 1]))
    assert_flight_is_valid(timed(lambda: simulate(s, kick)))


# --------------------------------------------------------------------------- sessions

COLUMNS = ["label", "speed_mps", "speed_kmh", "launch_deg", "azimuth_deg", "spin_rpm",
           "axis_tilt_deg", "rifle_deg", "contact_left_cm", "contact_up_cm", "speed", "",
           "cross_y_m", "cross_z_m", "land_x_m", "land_y_m", "flight_time_s"]
cell = st.one_of(st.sampled_from(["", "nan", "inf", "-inf", "1e308", "-1e308", "1e-300",
                                  "0", "25", "-3", "abc", '"', "\x00", "\ufeff", "3000",
                                  "x" * 300]),
                 st.floats(-5000, 5000).map(repr), st.text(max_size=8))


@st.composite
def csv_text(draw):
    header = draw(st.one_of(
        st.lists(st.sampled_from(COLUMNS), min_size=0, max_size=9),
        st.permutations(["label", "speed_mps", "launch_deg", "azimuth_deg", "spin_rpm",
                         "axis_tilt_deg"]),
        st.just(["speed_kmh", "launch_deg", "azimuth_deg", "contact_left_cm", "contact_up_cm"])))
    good = st.lists(st.sampled_from(["25", "12.5", "-3", "600", "90", "0", "1", "2.4", ""]),
                    min_size=len(header), max_size=len(header))
    rows = draw(st.lists(st.one_of(good, st.lists(cell, min_size=0, max_size=len(header) + 2)),
                         max_size=8))
    bom = draw(st.sampled_from(["", "\ufeff"]))
    end = draw(st.sampled_from(["\n", "\r\n"]))
    return bom + end.join([",".join(header), *(",".join(r) for r in rows)]) + end


@fuzz
@given(csv_text())
def test_any_session_csv_is_refused_in_one_line_or_flies(text):
    try:
        session = read_csv(text)
    except SessionError as exc:
        assert "\n" not in str(exc)
        event("refused whole")
        return
    event("flown" if session.kicks else "all rows bad")
    assert session.kicks or session.errors
    for line, message in session.errors:
        assert line >= 2 and "\n" not in message
    flown = timed(lambda: fly_session(load("default"), session, None))
    for f in flown:
        assert_flight_is_valid(f.flight)


# --------------------------------------------------------------------------- command lines

FLAGS = {
    "simulate": ["--kick", "--scenario", "--integrator", "--dt", "--aero", "--altitude",
                 "--temperature", "--humidity", "--spin-decay", "--json", "--ball"],
    "session": ["--scenario", "--player", "--export-csv", "--export-json", "--calibrate",
                "--objective", "--seed", "--calibrate-ball", "--ball"],
    "serve": ["--host", "--port", "--scenario"],
    "solve": ["--generations", "--seed", "--method", "--objective", "--player", "--scenario"],
}
flag_values = st.one_of(
    st.sampled_from(["-25,-1,0,0,50,0,0,1", "25,-1,0,0,50,0,0,1", "nan", "1e308", "-1",
                     "0", "0.5", "130", "paper", "euler", "nowhere", "/dev/null", "/",
                     "999.1.1.1", "::1", "65536", "1000000000", "academy", "forgiving",
                     "10" * 3000, ""]),
    st.text(max_size=10))


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(sorted(FLAGS)))
    argv = [command]
    if command == "session":
        argv.append(draw(st.sampled_from(["/dev/null", "/", "nowhere.csv",
                                          str(ROOT / "assets" / "sessions" / "example.csv")])))
    for flag in draw(st.lists(st.sampled_from(FLAGS[command]), max_size=4, unique=True)):
        argv.append(flag)
        if flag != "--json":
            argv.append(draw(flag_values))
    if command == "simulate" and draw(st.booleans()):
        argv.append("--trajectory")
    if command == "simulate" and "--kick" not in argv:
        argv += ["--kick", "25,-1,0,0,50,0,0,1"]
    if command == "serve":  # only bad set-ups: a good one would start serving
        argv += ["--host", draw(st.sampled_from(["999.1.1.1", "10.255.255.1", "a b"]))]
    if command in ("solve", "session"):  # the bad-input paths, not a minute of solving
        argv += ["--scenario", draw(st.sampled_from(["nowhere", "/dev/null", "/"]))]
    return argv


@settings(parent=fuzz, max_examples=max(10, FUZZ_EXAMPLES // 2))
@given(command_lines())
def test_command_lines_exit_0_or_2_with_one_line(capsys, argv):
    t0 = time.perf_counter()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors: one line (app.cli.OneLineParser)
        code = exc.code
    out = capsys.readouterr()
    assert time.perf_counter() - t0 < 20
    assert code in (0, 2), (argv, out.err)
    assert "Traceback" not in out.err and "internal error" not in out.err
    if code == 2:
        lines = out.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("freekick"), (argv, out.err)
    if code == 0:
        assert "nan" not in out.out.lower().replace("nanoseconds", "")


# --------------------------------------------------------------------------- GUI messages


@pytest.fixture(scope="module")
def app():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default", start=False)  # callbacks only: no solves in the sweep
    # The per-client flood limit would make the guard's answer depend on how fast
    # the examples run (hypothesis needs a replay to behave as the first run).
    a.guard.updates = RateLimit(per_second=1e12, burst=10**12)
    yield a
    a.stop()
    server.stop()


gui_values = st.one_of(scalars, st.lists(scalars, max_size=3),
                       st.dictionaries(st.text(max_size=4), scalars, max_size=2))


def input_handles(app) -> list:
    """The app's inputs with the choices each had at start, in a fixed order (the
    draw must not depend on what earlier examples did to the app)."""
    if not hasattr(app, "fuzz_handles"):
        handles = [h for h in app.server.gui._gui_input_handle_from_uuid.values()
                   if not isinstance(h, (viser.GuiButtonHandle, viser.GuiUploadButtonHandle))]
        app.fuzz_handles = [(h, list(getattr(h, "options", None) or [])[:6] or [0.0])
                            for h in sorted(handles, key=lambda h: h._impl.uuid)]
    return app.fuzz_handles


@settings(parent=fuzz, max_examples=FUZZ_EXAMPLES * 2)
@given(data=st.data())
def test_gui_values_a_client_sends_are_refused_or_keep_the_app_valid(app, data, capfd):
    """The guard decides as it does for a real client; what it lets through is
    applied as viser would, and the app's scenario stays valid and finite."""
    # Draw an index, not the handle: a failing example prints its draws, and some
    # handles' repr() raises.
    handles = input_handles(app)
    handle, options = handles[data.draw(st.integers(0, len(handles) - 1), label="control")]
    prop = data.draw(st.sampled_from(["value", "value", "value", "max", "disabled"]))
    value = data.draw(st.one_of(gui_values, st.sampled_from(options), st.floats(-100, 200),
                                st.integers(-10, 200_000)))
    if handle._impl.removed:  # a panel rebuilt its controls (after every draw: see above)
        return
    message = _messages.GuiUpdateMessage(handle._impl.uuid, {prop: value})
    app.guard.check_update(424242, message)
    event("accepted" if message.uuid else "refused")
    if message.uuid:  # accepted: set it the way viser's handler would
        assert prop == "value"
        timed(lambda: setattr(handle, "value", value))
    s = app.state.scenario
    from physics.scenario import validate

    validate(s)  # raises if a refused value slipped into the state
    assert all(math.isfinite(x) for x in (*s.ball_position_m, *s.target_m))
    assert 1 <= app.state.generations <= limits.MAX_GENERATIONS
    assert "Traceback" not in capfd.readouterr().err
