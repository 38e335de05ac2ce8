"""Issue 10: every case of its "Why" list, as a user and as an attacker would try
it, gets one clear line (exit 2 on the command line) or a valid answer; never a
traceback, a hang, NaN or unbounded memory. The property-based sweep over the
same inputs is tests/test_fuzz.py."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import msgspec
import numpy as np
import pytest
import viser
from viser import _messages
from viser_clients import wait_for as shared_wait_for
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.cli import main
from app.web.origin import OriginPolicy, viser_server
from app.web.rate import RateLimit
from physics import schema
from physics.coaching.session import MAX_ROWS, SessionError, read_csv, summary
from physics.player import PlayerError
from physics.player import from_dict as player_from_dict
from physics.scenario import ScenarioError, from_dict, load

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_JSON = json.loads((ROOT / "assets" / "scenarios" / "default.json").read_text())
PAPER_JSON = json.loads((ROOT / "assets" / "scenarios" / "paper.json").read_text())
ACADEMY_JSON = json.loads((ROOT / "assets" / "players" / "academy.json").read_text())
EXAMPLE_CSV = ROOT / "assets" / "sessions" / "example.csv"
KICK = "23,-1,-0.05,0.35,50,0,0,1"
HEADER = "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg"


def put(data: dict, path: str, value) -> dict:
    data = copy.deepcopy(data)
    node = data
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    return data


def cli(capsys, *args: str) -> tuple[int, str, str]:
    """The command in-process: (exit status, stdout, stderr)."""
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line_error(code: int, err: str, words: str) -> None:
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines and words in lines[-1], err
    assert "Traceback" not in err and "internal error" not in err


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# --------------------------------------------------------------------------- tracebacks


@pytest.mark.parametrize("command", [
    ["simulate", "--kick", KICK, "--scenario"],
    ["solve", "--player"],
    ["serve", "--scenario"],
    ["robustness", "--kick", KICK, "--player"],
])
def test_deeply_nested_json_is_one_line(tmp_path, capsys, command):
    path = write(tmp_path, "deep.json", "[" * 100_000)
    code, _, err = cli(capsys, *command, path)
    one_line_error(code, err, "nested too deeply")


@pytest.mark.parametrize("path, value, words", [
    ("aero", ["paper"], "field 'aero' must be one of"),
    ("integrator", {"method": ["rk4"], "dt": 0.01}, "field 'integrator.method' must be one of"),
    ("ga", [1, 2], "field 'ga' must be an object"),
    ("ball.mass", 1e-300, "field 'ball.mass' must lie in"),
    ("gravity", 1e308, "field 'gravity' must lie in [0, 30]"),
    ("air.wind", [1e308, 0, 0], "field 'air.wind[0]' must lie in"),
    ("cost_weights", [0, 0], "field 'cost_weights[0]' must lie in (0"),
    ("t_max", 1e9, "field 't_max' must lie in (0, 30]"),
])
def test_scenario_values_that_crashed_or_flew_nan(tmp_path, capsys, path, value, words):
    path_ = write(tmp_path, "s.json", json.dumps(put(DEFAULT_JSON, path, value)))
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--scenario", path_)
    one_line_error(code, err, words)


def test_air_density_of_1e308_in_the_paper_scenario(tmp_path, capsys):
    path = write(tmp_path, "s.json", json.dumps(put(PAPER_JSON, "air.density", 1e308)))
    code, _, err = cli(capsys, "solve", "--scenario", path)
    one_line_error(code, err, "field 'air.density' must lie in [0, 5]")


@pytest.mark.parametrize("digits", [400, 5000])
def test_integers_too_big_for_a_float(tmp_path, capsys, digits):
    text = json.dumps(DEFAULT_JSON).replace('"radius": 0.11', '"radius": ' + "1" * digits)
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--scenario",
                       write(tmp_path, "s.json", text))
    one_line_error(code, err, "field 'ball.radius' must be a finite number")
    player = put(ACADEMY_JSON, "limits.max_speed_mps", 0)
    text = json.dumps(player).replace('"max_speed_mps": 0', '"max_speed_mps": ' + "9" * digits)
    code, _, err = cli(capsys, "solve", "--player", write(tmp_path, "p.json", text))
    one_line_error(code, err, "field 'limits.max_speed_mps' must be a finite number")


@pytest.mark.parametrize("population, generations", [(10**10, 5), (10**8, 5), (24, 10**9)])
def test_ga_budgets_have_ceilings(population, generations):
    ga = {"population": population, "parents": 6, "children": 6, "new": population - 12,
          "generations": generations, "refocus_every": 10}
    with pytest.raises(ScenarioError, match=r"must lie in 1-10\d?,000"):
        from_dict(put(DEFAULT_JSON, "ga", ga))
    ga.update(population=5000, new=5000 - 12, generations=1000)
    with pytest.raises(ScenarioError, match="exceed the budget"):
        from_dict(put(DEFAULT_JSON, "ga", ga))


def test_a_200000_character_cell(tmp_path, capsys):
    text = HEADER + "\nk," + "1" * 200_000 + ",15,0,500,90\n"
    code, _, err = cli(capsys, "session", write(tmp_path, "s.csv", text))
    one_line_error(code, err, "line 2 is 200,")
    text = "label,speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg\n" \
           "\"" + "x" * 1500 + "\",25,15,0,500,90\n"
    session = read_csv(text)
    assert not session.kicks and "'label' is 1,500 characters" in session.errors[0][1]


@pytest.mark.parametrize("flag", ["--export-csv", "--export-json", "--calibrate"])
def test_export_to_a_missing_folder_or_a_folder(tmp_path, capsys, flag):
    extra = ["--player", "academy"] if flag == "--calibrate" else []
    code, _, err = cli(capsys, "session", str(EXAMPLE_CSV), flag,
                       str(tmp_path / "nowhere" / "out.json"), *extra)
    one_line_error(code, err, "does not exist")
    code, _, err = cli(capsys, "session", str(EXAMPLE_CSV), flag, str(tmp_path), *extra)
    one_line_error(code, err, "is a folder")


# --------------------------------------------------------------------------- hangs


def test_generations_of_a_billion_are_refused_at_once(capsys, tmp_path):
    t0 = time.perf_counter()
    code, _, err = cli_argparse(capsys, "solve", "--method", "paper", "--generations",
                                "1000000000")
    assert code == 2 and "must lie in 1-100000" in err
    path = write(tmp_path, "s.json", json.dumps(put(PAPER_JSON, "ga.generations", 10**9)))
    code, _, err = cli(capsys, "solve", "--scenario", path, "--method", "paper")
    one_line_error(code, err, "field 'ga.generations' must lie in 1-100,000")
    path = write(tmp_path, "t.json", json.dumps(put(put(DEFAULT_JSON, "integrator.dt", 1000),
                                                   "t_max", 1e9)))
    code, _, err = cli(capsys, "solve", "--scenario", path)
    one_line_error(code, err, "must lie in")
    assert time.perf_counter() - t0 < 10


def cli_argparse(capsys, *args: str) -> tuple[int, str, str]:
    """argparse's own errors exit through SystemExit(2) with one error line."""
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


# --------------------------------------------------------------------------- wrong answers


def test_a_coarse_euler_step_is_refused_and_simulate_says_which_flag(tmp_path, capsys):
    path = write(tmp_path, "s.json", json.dumps(put(DEFAULT_JSON, "integrator",
                                                   {"method": "euler", "dt": 0.05})))
    code, _, err = cli(capsys, "solve", "--scenario", path)
    one_line_error(code, err, "field 'integrator.dt' must lie in [1e-05, 0.002] s")
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--integrator", "euler")
    one_line_error(code, err, "add --dt 0.001")
    code, out, err = cli(capsys, "simulate", "--kick", KICK, "--integrator", "euler",
                         "--dt", "0.001", "--json")
    assert code == 0, err


def test_solve_reports_no_goal_that_simulate_does_not_fly(capsys):
    code, out, err = cli(capsys, "solve", "--json")
    assert code == 0, err
    solved = json.loads(out)
    kick = ",".join(repr(g) for g in solved["kick"])
    code, out, err = cli(capsys, "simulate", f"--kick={kick}", "--json")
    assert code == 0, err
    assert json.loads(out)["outcome"] == solved["outcome"]


@pytest.mark.parametrize("kick, words", [
    ("1e308,-1,0,0,50,0,0,1", "the speed s must lie in (0, 150] m/s"),
    ("25,-1,0,0,1e308,0,0,1", "the spin w must lie in [0, 1000] rad/s"),
    ("25,-1e308,0,0,50,0,0,1", "direction and axis components"),
    ("25,-1,0,0,50,0,0,1e308", "direction and axis components"),
])
def test_huge_kicks_are_refused_not_flown_to_nan(capsys, kick, words):
    code, out, err = cli(capsys, "simulate", "--kick", kick, "--json")
    one_line_error(code, err, words)
    assert "nan" not in out.lower() and "inf" not in out.lower()


def test_negative_first_number_of_a_kick_works_without_the_equals_sign(capsys):
    code, _, err = cli(capsys, "simulate", "--kick", "-25,-1,0,0,50,0,0,1")
    one_line_error(code, err, "the speed s must lie in (0, 150]")  # read, and refused
    code, out, err = cli(capsys, "robustness", "--player", "academy", "--kick",
                         "25,-1,-0.1,0.2,50,0,0,1", "--n", "50", "--json")
    assert code == 0, err


# --------------------------------------------------------------------------- silently ignored


@pytest.mark.parametrize("path, words", [
    ("spin_decay", "unknown key 'spin_decay'; did you mean 'spin_decay_s'?"),
    ("Aero", "unknown key 'Aero'; did you mean 'aero'?"),
    ("wall.yaw", "unknown key 'wall.yaw'; did you mean 'wall.yaw_deg'?"),
    ("ball.radious", "unknown key 'ball.radious'; did you mean 'ball.radius'?"),
    ("ga.generation", "unknown key 'ga.generation'; did you mean 'ga.generations'?"),
])
def test_misspelt_keys_are_refused_with_the_nearest_name(path, words):
    with pytest.raises(ScenarioError, match=words.replace("?", r"\?")):
        from_dict(put(DEFAULT_JSON, path, 5))


def test_a_players_misspelt_limit_is_refused():
    with pytest.raises(PlayerError, match="unknown key 'limits.max_spin'"):
        player_from_dict(put(ACADEMY_JSON, "limits.max_spin", 900))
    with pytest.raises(PlayerError, match="did you mean 'scatter.speed_mps'"):
        player_from_dict(put(ACADEMY_JSON, "scatter.speed_mp", 1.0))


def test_duplicate_csv_columns_are_refused():
    with pytest.raises(SessionError, match="'speed_mps' appear more than once"):
        read_csv("speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg,speed_mps\n"
                 "25,15,0,500,90,30\n")


def test_humidity_takes_a_percentage_and_refuses_a_fraction(capsys):
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--humidity", "0.5")
    one_line_error(code, err, "--humidity takes a percentage from 0 to 100; 0.5 reads as a "
                              "fraction (write 50 for 50 %)")
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--humidity", "50")
    assert code == 0, err


def test_header_only_and_all_bad_csv_say_so_in_one_line(tmp_path, capsys):
    code, _, err = cli(capsys, "session", write(tmp_path, "h.csv", HEADER + "\n"))
    one_line_error(code, err, "has a header but no kicks")
    bad = HEADER + "\na,99,15,0,500,90\nb,0,15,0,500,90\n"
    code, out, err = cli(capsys, "session", write(tmp_path, "b.csv", bad))
    one_line_error(code, err, "no usable kicks: all 2 rows are bad")
    assert "line 2: skipped" in err and "line 3: skipped" in err  # warnings: on stderr


def test_a_bom_is_accepted_everywhere(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(DEFAULT_JSON), encoding="utf-8-sig")
    assert load(str(path)) == load("default")
    player = tmp_path / "p.json"
    player.write_text(json.dumps(ACADEMY_JSON), encoding="utf-8-sig")
    code, _, err = cli(capsys, "robustness", "--player", str(player), "--kick", KICK,
                       "--n", "20", "--scenario", str(path))
    assert code == 0, err
    csv_path = tmp_path / "s.csv"
    csv_path.write_text(EXAMPLE_CSV.read_text(), encoding="utf-8-sig")
    assert len(read_csv(csv_path.read_text(encoding="utf-8"))
               .kicks) == len(read_csv(EXAMPLE_CSV.read_text()).kicks)


# --------------------------------------------------------------------------- misleading


@pytest.mark.parametrize("host, words", [
    ("999.1.1.1", "--host '999.1.1.1' is not an address of this computer or a name"),
    ("10.255.255.1", "--host '10.255.255.1' is not an address of this computer"),
    ("a b", "--host 'a b' is not a host name"),
])
def test_a_bad_host_is_a_bad_host(capsys, host, words):
    code, _, err = cli(capsys, "serve", "--host", host, "--port", "8765")
    one_line_error(code, err, words)
    assert "taken" not in err


def test_ipv6_loopback_is_not_called_a_taken_port():
    from app.cli.serve import check_port

    check_port("::1", 0)  # no error: this machine has ::1 (the test's own premise)


# --------------------------------------------------------------------------- no tracebacks at all


def test_the_command_line_never_prints_a_traceback():
    """As a user runs it: a new process, a crafted scenario."""
    out = subprocess.run([sys.executable, "-m", "app.cli", "simulate", "--kick", KICK,
                          "--scenario", "/dev/null"], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "not valid JSON" in out.stderr


# --------------------------------------------------------------------------- the schema itself


def test_json_size_and_depth_caps():
    with pytest.raises(ValueError, match="nested too deeply"):
        schema.parse_json("[" * (schema.MAX_JSON_DEPTH + 1) + "]" * (schema.MAX_JSON_DEPTH + 1),
                          "x", ValueError)
    assert schema.parse_json("[" * schema.MAX_JSON_DEPTH + "]" * schema.MAX_JSON_DEPTH,
                             "x", ValueError) is not None
    with pytest.raises(ValueError, match="the limit is 1,000,000"):
        schema.parse_json(" " * (schema.MAX_JSON_BYTES + 1), "x", ValueError)


def test_every_shipped_scenario_and_player_still_loads():
    from physics.player import load_player, shipped_players
    from physics.scenario import shipped_names

    for name in shipped_names():
        assert load(name).name == name
    for name in shipped_players():
        assert load_player(name).name == name


def test_the_scenario_api_checks_what_the_file_checks():
    s = load("default")
    for change, words in ((dict(gravity_mps2=float("nan")), "'gravity' must be a finite"),
                          (dict(ball_mass_kg=1e-300), "'ball.mass' must lie in"),
                          (dict(aero=["paper"]), "'aero' must be one of"),
                          (dict(wind_mps=(1e308, 0.0, 0.0)), "'air.wind[0]'"),
                          (dict(dt_s=0.5), "'integrator.dt' must lie in")):
        with pytest.raises(ScenarioError, match=words.replace("[", r"\[")):
            s.replace(**change)


def test_a_calibrated_profile_always_reads_back():
    from physics.coaching.session import calibrate
    from physics.player import load_player

    text = HEADER + "\na,59,80,89,0,0\nb,1,-80,-89,3000,180\nc,30,0,0,1500,-90\n"
    session = read_csv(text)
    profile = calibrate(load_player("academy"), session.kicks)
    assert player_from_dict(profile.to_json()) == profile
    assert summary(session.kicks)["tilt_deg"]["sd"] <= 180.0


def test_too_many_rows_are_refused_whole():
    rows = "\n".join(f"k{i},25,15,0,500,90" for i in range(MAX_ROWS + 1))
    with pytest.raises(SessionError, match=f"more than {MAX_ROWS} kicks"):
        read_csv(HEADER + "\n" + rows)
    big = HEADER + "\n" + "\n".join("k,25,15,0,500,90" for _ in range(100_000))
    with pytest.raises(SessionError, match="the limit is 1,000,000"):
        read_csv(big)


def test_rate_limit_refills():
    now = [0.0]
    limit = RateLimit(per_second=1.0, burst=2, clock=lambda: now[0])
    assert limit.allow("a") and limit.allow("a") and not limit.allow("a")
    assert limit.allow("b")  # per client
    now[0] = 1.0
    assert limit.allow("a") and not limit.allow("a")
    assert all(limit.allow(None) for _ in range(100))  # the server itself


# --------------------------------------------------------------------------- the websocket


def handshake(port: int, origin: str | None) -> bool:
    headers = {"Origin": origin} if origin else {}
    try:
        ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                     additional_headers=headers, open_timeout=10)
    except InvalidStatus as exc:
        assert exc.response.status_code == 403
        return False
    ws.recv(timeout=10)  # the state arrives
    ws.close()
    return True


def test_the_websocket_refuses_foreign_origins():
    server, policy = viser_server("127.0.0.1", 0, verbose=False)
    try:
        port = server.get_port()
        assert handshake(port, f"http://localhost:{port}")
        assert handshake(port, f"http://127.0.0.1:{port}")
        assert handshake(port, None)  # a program, not a page
        for origin in ("http://evil.example", f"http://evil.example:{port}",
                       f"http://127.0.0.1:{port + 1}", "null", f"file://localhost:{port}"):
            assert not handshake(port, origin), origin
        assert policy.refused == 5
    finally:
        server.stop()


def test_a_server_on_every_interface_takes_its_own_addresses_only():
    import socket

    policy = OriginPolicy("0.0.0.0", 8080)
    own = socket.gethostbyname(socket.gethostname())
    assert policy.allows(f"http://{own}:8080") and policy.allows("http://localhost:8080")
    assert policy.allows(f"http://{socket.gethostname()}:8080")
    assert not policy.allows("http://203.0.113.9:8080")  # TEST-NET-3: not this machine
    assert not policy.allows(f"http://{own}:8081")
    bound = OriginPolicy("127.0.0.1", 8080)
    assert not bound.allows("http://203.0.113.9:8080")


# --------------------------------------------------------------------------- the app's clients


@pytest.fixture(scope="module")
def app():
    from app.gui.main import build_app

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    a = build_app(server, "default")
    yield a
    a.stop()
    server.stop()


class RawClient:
    """A websocket client that speaks viser's protocol, as a crafted page would."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                          max_size=None)
        self.received: list[bytes] = []
        self.stop = threading.Event()
        self.send(_messages.ViewerCameraMessage((1, 0, 0, 0), (30, 0, 3), 1.0, 0.01, 1000.0,
                                                480, 640, (0, 0, 1), (0, 0, 1)))
        threading.Thread(target=self.drain, daemon=True).start()

    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set(self, handle, value) -> None:
        self.send(_messages.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def drain(self) -> None:
        while not self.stop.is_set():
            try:
                self.received.append(self.ws.recv(timeout=0.2))
            except TimeoutError:
                continue
            except Exception:
                return

    def close(self) -> None:
        self.stop.set()
        self.ws.close()


def wait_for(predicate, timeout=20.0, what="condition"):
    """tests/viser_clients.py's wait_for with this file's timeout and poll step."""
    shared_wait_for(predicate, timeout, what, step=0.01)


@pytest.fixture
def client(app):
    before = set(app.server.get_clients())
    c = RawClient(app.server.get_port())
    wait_for(lambda: set(app.server.get_clients()) - before, what="the client")
    c.id = (set(app.server.get_clients()) - before).pop()
    yield c
    c.close()


def test_crafted_gui_values_are_refused_on_the_server(app, client, capfd):
    c = app.controls.c
    generations = app.state.generations
    ball = app.state.scenario.ball_position_m
    for handle, value in ((c.generations, 1e9), (c.generations, 12.5), (c.ball_x, float("nan")),
                          (c.ball_x, 1e308), (c.ball_x, "abc"), (c.scenario, "../../etc/x"),
                          (c.method, ["paper"]), (c.wall_on, "yes"), (app.panels.progress, 0.5)):
        n = len(app.guard.refused)
        client.set(handle, value)
        wait_for(lambda n=n: len(app.guard.refused) > n, what=f"{type(handle).__name__}={value!r}")
    # A prop the browser never sends, and a press of a disabled button.
    client.send(_messages.GuiUpdateMessage(c.generations._impl.uuid, {"max": 1e12}))
    wait_for(lambda: "the server's to set" in app.guard.refused[-1][1])
    assert c.generations.max == 100_000
    assert app.panels.stop_button.disabled
    client.set(app.panels.stop_button, True)
    wait_for(lambda: "is disabled" in app.guard.refused[-1][1])
    # Nothing reached the state, and the server said why to that client.
    assert app.state.generations == generations
    assert app.state.scenario.ball_position_m == ball
    assert all(cid == client.id for cid, _ in app.guard.refused[-11:])
    # A good value still goes through.
    client.set(c.generations, "321")  # typed as text (app/web/guard.py TypedNumber)
    wait_for(lambda: app.state.generations == 321, what="a good value")
    client.set(c.generations, "500")
    wait_for(lambda: app.state.generations == 500)
    time.sleep(0.3)
    assert "Traceback" not in capfd.readouterr().err


def test_an_upload_over_the_limit_is_dropped_before_it_is_buffered(app, client):
    from app.web.guard import MAX_UPLOAD_BYTES

    up = app.coaching.c.upload
    n = len(app.guard.refused)
    client.send(_messages.FileTransferStartUpload(up._impl.uuid, "t1", "big.csv", "text/csv",
                                                  part_count=1000, size_bytes=10**9))
    wait_for(lambda: len(app.guard.refused) > n)
    assert "the limit is 1,000,000" in app.guard.refused[-1][1]
    assert "t1" not in app.server.gui._current_file_upload_states
    # One that lies about its size is dropped as its parts pass the limit.
    client.send(_messages.FileTransferStartUpload(up._impl.uuid, "t2", "lie.csv", "text/csv",
                                                  part_count=3, size_bytes=10))
    wait_for(lambda: "t2" in app.server.gui._current_file_upload_states)
    part = b"x" * (MAX_UPLOAD_BYTES // 2 + 1)
    for i in range(3):
        client.send(_messages.FileTransferPart(up._impl.uuid, "t2", i, part))
    wait_for(lambda: "over the limit" in app.guard.refused[-1][1], what="the lie")
    assert "t2" not in app.server.gui._current_file_upload_states


def test_solve_is_rate_limited_per_screen(app):
    class Event:
        client = None
        client_id = 987654

    on_solve = app.panels.solve_button._impl.update_cb[0]
    app.solve_limit.clock = lambda: 0.0  # no refill during the test
    try:
        wait_for(lambda: not app.state.solving, timeout=120)
        for _ in range(3):  # a burst of three is a coach's double (or triple) tap
            on_solve(Event())
            assert app.state.solving
            app.worker.request_cancel()
            wait_for(lambda: not app.state.solving, timeout=60)
        on_solve(Event())  # the fourth in a row from that screen
        assert not app.state.solving
        Event.client_id = 123  # another screen is not held up
        on_solve(Event())
        assert app.state.solving
        app.worker.request_cancel()
        wait_for(lambda: not app.state.solving, timeout=60)
    finally:
        app.solve_limit.clock = time.monotonic


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def test_uploads_are_bounded_and_clear_frees_the_session(app):
    rows = "\n".join(f"k{i},{20 + i % 10},{12 + i % 7},{-3 + i % 5},{400 + i % 300},{80 + i % 40}"
                     for i in range(MAX_ROWS))
    content = (HEADER + "\n" + rows + "\n").encode()
    k = app.coaching.c
    app.coaching.import_csv("full.csv", content)  # warm up: the first flights compile nothing
    wait_for(lambda: len(app.state.flown) == MAX_ROWS, timeout=120, what="1000 kicks flown")
    k.clear.value = True
    wait_for(lambda: not app.state.flown)
    base = rss_mb()
    for _ in range(3):
        app.coaching.import_csv("full.csv", content)
        wait_for(lambda: len(app.state.flown) == MAX_ROWS, timeout=120)
        # A second file on top would pass the session's cap: refused, nothing kept.
        app.coaching.import_csv("more.csv", content)
        assert len(app.state.measured) == MAX_ROWS
        k.clear.value = True
        wait_for(lambda: not app.state.flown and not app.state.measured)
    assert rss_mb() - base < 100, "upload-and-clear keeps memory"
    # A 100,000-row file is refused before it is parsed.
    big = (HEADER + "\n" + "\n".join("k,25,15,0,500,90" for _ in range(100_000))).encode()
    t0 = time.perf_counter()
    app.coaching.import_csv("huge.csv", big)
    assert time.perf_counter() - t0 < 1.0 and not app.state.measured


def test_the_upload_button_lets_go_of_the_file(app):
    up = app.coaching.c.upload
    up._impl.value = viser.UploadedFile("s.csv", EXAMPLE_CSV.read_bytes())

    class Event:
        client = None
        client_id = None

    app.coaching.on_upload(Event())
    assert up.value.content == b""
    wait_for(lambda: len(app.state.flown) == 12)
    app.coaching.c.clear.value = True
    wait_for(lambda: not app.state.flown)


def test_numbers_set_through_the_api_are_checked_too(app):
    """`disabled` and bounds are the browser's; the callbacks check with the server's."""
    from app.gui.panels.controls import solver_settings_problem

    assert solver_settings_problem("needle: hit the target", "paper", 10**9, 0, "scenario")
    assert solver_settings_problem("needle: hit the target", "paper", float("nan"), 0,
                                   "scenario")
    assert solver_settings_problem("bogus", "paper", 10, 0, "scenario")
    assert solver_settings_problem("needle: hit the target", "paper", 10, 0, "scenario") is None
    assert np.isfinite(app.state.generations)


def test_messages_viser_cannot_read_are_one_line_in_the_log(app, capfd, caplog):
    port = app.server.get_port()
    proto = [f"viser-v{viser.__version__}"]
    for payload in (b"\x00\x01garbage", "a text frame", msgspec.msgpack.encode({"type": "Nope"}),
                    msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": 5})):
        ws = connect(f"ws://127.0.0.1:{port}", subprotocols=proto)
        ws.send(payload)
        try:
            ws.recv(timeout=5)
            ws.recv(timeout=5)
        except Exception:
            pass  # the server hangs up on it
        ws.close()
    time.sleep(0.5)
    assert "Traceback" not in capfd.readouterr().err
    records = [r for r in caplog.records if r.name == "websockets.server"]
    assert len(records) >= 4 and all(r.exc_info is None for r in records)
    assert all("a client sent a message the server cannot read" in r.getMessage()
               for r in records)


def test_malformed_updates_and_uploads_are_refused(app, client, capfd):
    c = app.controls.c
    n = len(app.guard.refused)
    client.send(_messages.GuiUpdateMessage(c.generations._impl.uuid, [1, 2]))
    wait_for(lambda: len(app.guard.refused) > n)
    up = app.coaching.c.upload
    client.send(_messages.FileTransferStartUpload(up._impl.uuid, "t4", "x.csv", "text/csv",
                                                  part_count=2, size_bytes=10))
    wait_for(lambda: "t4" in app.server.gui._current_file_upload_states)
    for index, content in ((0, "text, not bytes"), (-1, b"1"), (7, b"1"), ("zero", b"1")):
        client.ws.send(msgspec.msgpack.encode({
            "type": "FileTransferPart", "source_component_uuid": up._impl.uuid,
            "transfer_uuid": "t4", "part_index": index, "content": content}))
    time.sleep(0.5)
    state = app.server.gui._current_file_upload_states.get("t4")
    assert state is None or state["parts"] == {}  # nothing buffered (or the client dropped)
    assert "Traceback" not in capfd.readouterr().err


def test_the_solve_stops_when_the_last_screen_leaves(app):
    wait_for(lambda: not app.state.solving, timeout=120)
    assert not app.server.get_clients()
    c = RawClient(app.server.get_port())
    wait_for(lambda: app.server.get_clients(), what="the screen")
    app.controls.c.method.value = "paper"
    app.controls.c.generations.value = 100_000
    try:
        assert app.worker.request_solve()
        wait_for(lambda: len(app.state.history) >= 2, timeout=60, what="the solve to start")
        c.close()  # the only screen goes: nobody waits for the result
        wait_for(lambda: not app.state.solving, timeout=20, what="the solve to stop")
    finally:
        app.controls.c.generations.value = 500
        app.controls.c.method.value = "default"


def test_url_hosts():
    from app.cli.serve import url_host

    assert url_host("127.0.0.1") == "localhost" and url_host("::1") == "[::1]"
    assert url_host("0.0.0.0") == "0.0.0.0" and url_host("fd00::2") == "[fd00::2]"


def test_exported_csv_does_not_carry_formulas_from_an_upload():
    from physics.coaching.export import session_csv

    session = read_csv(HEADER + '\n"=HYPERLINK(""http://evil.example"")",25,15,0,500,90\n'
                                "@SUM(A1),25,15,0,500,90\n")
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(session_csv(fly_session_default(session)))))
    assert rows[0]["label"].startswith("'=") and rows[1]["label"] == "'@SUM(A1)"


def fly_session_default(session):
    from physics.coaching.session import fly_session

    return fly_session(load("default"), session, None)


def test_an_integer_beyond_any_float_is_refused_not_raised(app):
    from app.web.guard import value_problem
    from physics.schema import finite

    assert value_problem(app.controls.c.ball_x, 10**400) == "must be a finite number"
    assert not finite(10**400)


@pytest.mark.parametrize("command", [["simulate", "--kick", KICK, "--scenario", "/dev/zero"],
                                     ["solve", "--player", "/dev/zero"],
                                     ["session", "/dev/zero"]])
def test_an_endless_file_is_read_with_a_bound(capsys, command):
    t0 = time.perf_counter()
    code, _, err = cli(capsys, *command)
    one_line_error(code, err, "is over 4,000,000 bytes")
    assert time.perf_counter() - t0 < 10


def test_a_pipe_is_refused_not_waited_on(tmp_path, capsys):
    import os

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    code, _, err = cli(capsys, "session", str(fifo))
    one_line_error(code, err, "a pipe, not a file")
    code, _, err = cli(capsys, "simulate", "--kick", KICK, "--scenario", str(fifo))
    one_line_error(code, err, "a pipe, not a file")


def test_a_crafted_target_drag_is_ignored(app):
    class Dragged:  # what a transform-controls message could carry
        position = (float("nan"), 1e308, float("inf"))

    before = app.state.scenario
    app.controls.on_target_drag(Dragged())
    assert app.state.scenario is before


def test_solve_has_a_wall_clock_ceiling(capsys):
    code, _, err = cli_argparse(capsys, "solve", "--time-limit", "1e9")
    assert code == 2 and "must lie in (0, 3600] s" in err
    t0 = time.perf_counter()
    code, out, err = cli(capsys, "solve", "--scenario", "paper", "--method", "paper",
                         "--generations", "100000", "--time-limit", "0.5", "--json")
    assert code == 0, err
    assert "time_budget_s" in json.loads(out)["stop_reasons"]
    assert time.perf_counter() - t0 < 30


def test_pictures_and_downloads_are_rate_limited_per_screen(app):
    class Screen:
        client_id = 55555
        renders = 0
        downloads = 0

        def get_render(self, *args, **kwargs):
            Screen.renders += 1
            raise TimeoutError("no browser here")

        def add_notification(self, *args, **kwargs):
            pass

        def send_file_download(self, *args, **kwargs):
            Screen.downloads += 1

    class Event:
        client = Screen()
        client_id = Screen.client_id

    for _ in range(5):
        app.coaching.on_picture(Event())
    assert Screen.renders == 2  # then refused without holding a thread
    for _ in range(20):
        app.coaching.send(Event.client, "freekick-kick.json", lambda: b"{}")
    assert Screen.downloads == 10


def test_open_websockets_are_capped():
    from app.web import origin

    server, policy = viser_server("127.0.0.1", 0, verbose=False)
    sockets = []
    try:
        port = server.get_port()
        for _ in range(origin.MAX_CLIENTS):
            sockets.append(connect(f"ws://127.0.0.1:{port}",
                                   subprotocols=[f"viser-v{viser.__version__}"]))
        wait_for(lambda: policy.live() == origin.MAX_CLIENTS)
        with pytest.raises(InvalidStatus) as exc:
            connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"])
        assert exc.value.response.status_code == 503
        sockets.pop().close()
        wait_for(lambda: policy.live() < origin.MAX_CLIENTS)
        assert handshake(port, None)  # a place is free again
    finally:
        for ws in sockets:
            ws.close()
        server.stop()
