"""The `freekick` command as a user runs it: JSON out, clear one-line errors."""

import json
import subprocess
import sys

import pytest

TABLE1 = "56.2833,-0.3043,-0.9282,0.2287,146.8512,0.6590,-0.0631,-0.7495"


def run(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_simulate_json_matches_the_api():
    from physics.flight import simulate
    from physics.kick import Kick
    from physics.scenario import load

    out = run("simulate", "--scenario", "paper", "--kick", TABLE1, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["outcome"] in {"goal", "wall", "over", "wide", "short", "net", "timeout", "saved"}
    flight = simulate(load("paper"), Kick.from_genes([float(x) for x in TABLE1.split(",")]))
    assert data["outcome"] == flight.outcome
    assert data["cost"] == flight.cost
    assert data["t_s"] == flight.t_s
    assert data["end_m"] == list(flight.end_m)
    assert "t" not in data and "end" not in data  # one key per value (issue 29)


def test_simulate_integrator_flag_changes_the_scheme():
    euler = json.loads(run("simulate", "--scenario", "paper", "--kick", TABLE1, "--json").stdout)
    rk4 = json.loads(run("simulate", "--scenario", "paper", "--kick", TABLE1, "--json",
                         "--integrator", "rk4").stdout)
    assert euler["force_evaluations"] == 500
    assert rk4["force_evaluations"] == 2000  # RK4 at the paper's dt of 1 ms
    assert euler["end_m"] != rk4["end_m"]


def test_air_flags_change_the_flight_as_the_api_does():
    from physics.atmosphere import Conditions
    from physics.flight import simulate
    from physics.kick import Kick
    from physics.scenario import load

    kick = "25,-1,-0.12,0.16,60,0,0,1"
    base = json.loads(run("simulate", "--kick", kick, "--json").stdout)
    paper = json.loads(run("simulate", "--kick", kick, "--json", "--aero", "paper").stdout)
    la_paz = json.loads(run("simulate", "--kick", kick, "--json", "--altitude", "3637",
                            "--temperature", "12", "--humidity", "40").stdout)
    s = load("default").with_conditions(Conditions(3637.0, 12.0, 0.4))
    expect = simulate(s, Kick.from_genes([float(x) for x in kick.split(",")]))
    assert la_paz["end_m"] == list(expect.end_m)
    # Thinner air: less drag, so the ball reaches the goal line sooner than at sea level;
    # the paper's far lower drag sooner still.
    assert paper["t_s"] < la_paz["t_s"] < base["t_s"]
    text = run("simulate", "--kick", kick, "--altitude", "2240").stdout
    assert "measured aerodynamics, 2240 m" in text


def test_simulate_text_has_the_coaching_terms():
    out = run("simulate", "--scenario", "default", "--kick", "27,-1,-0.05,0.2,60,0,0,1")
    assert out.returncode == 0
    for words in ("outcome", "km/h", "rpm", "strike the ball", "miss"):
        assert words in out.stdout


@pytest.mark.parametrize("args, words", [
    (["simulate", "--scenario", "nowhere", "--kick", TABLE1], "no scenario named"),
    (["simulate", "--kick", "1,2,3"], "8 comma-separated"),
    (["simulate", "--kick", "a,b,c,d,e,f,g,h"], "must be numbers"),
    (["simulate", "--kick", "27,0,0,0,60,0,0,1"], "zero vector"),
    (["simulate", "--kick", "nan,-1,0,0,60,0,0,1"], "finite"),
    (["simulate", "--kick", TABLE1, "--integrator", "verlet"], "invalid choice"),  # issue 21
    (["simulate"], "--kick"),
    (["simulate", "--kick", TABLE1, "--aero", "magic"], "invalid choice"),
    (["simulate", "--kick", TABLE1, "--altitude", "30000"], "--altitude must be between"),
    (["simulate", "--kick", TABLE1, "--humidity", "130"], "--humidity must be a percentage"),
    (["simulate", "--kick", TABLE1, "--temperature", "hot"], "must be a number"),
    (["solve", "--spin-decay", "-3"], "--spin-decay must not be negative"),
])
def test_bad_input_is_one_line_and_exit_2(args, words):
    out = run(*args)
    assert out.returncode == 2
    assert words in out.stderr
    assert "Traceback" not in out.stderr


def test_bad_scenario_file(tmp_path):
    path = tmp_path / "s.json"
    data = json.loads(open("assets/scenarios/paper.json").read())
    data["ball"]["mass"] = -1
    path.write_text(json.dumps(data))
    out = run("simulate", "--scenario", str(path), "--kick", TABLE1)
    assert out.returncode == 2 and "ball.mass" in out.stderr and "Traceback" not in out.stderr


def start_serve(port):
    import os

    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if "open http://" in line or proc.poll() is not None:
            break
    return proc, "".join(lines)


def test_serve_binds_localhost_refuses_a_taken_port_and_stops_on_ctrl_c():
    import signal
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc, text = start_serve(port)
    try:
        assert f"open http://localhost:{port}" in text
        # The page is served on 127.0.0.1 (the default host).
        from urllib.request import urlopen

        with urlopen(f"http://127.0.0.1:{port}/", timeout=10) as page:
            assert page.status == 200
        taken = run("serve", "--port", str(port))
        assert taken.returncode == 2 and f"port {port}" in taken.stderr
        assert "Traceback" not in taken.stderr
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0 and "stopping" in out and "Traceback" not in out
    finally:
        if proc.poll() is None:
            proc.kill()


def test_robustness_json_matches_the_api():
    from physics.chance import evaluate
    from physics.kick import Kick
    from physics.player import load_player
    from physics.scenario import load

    kick = "26,-1,-0.12,0.3,55,0.2,-0.3,0.93"
    out = run("robustness", "--player", "academy", "--kick", kick, "--n", "500", "--seed", "3",
              "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    player = load_player("academy")
    r = evaluate(player.for_scenario(load("default")),
                 Kick.from_genes([float(x) for x in kick.split(",")]), player.scatter, 500, 3)
    assert data["p_goal"] == r.p_goal and data["n"] == 500
    assert data["ci95"][0] <= data["p_goal"] <= data["ci95"][1]
    text = run("robustness", "--player", "elite", "--kick", kick).stdout
    assert "P(goal)" in text and "ellipse" in text and "wall" in text


def test_session_command_flies_reports_and_calibrates(tmp_path):
    bad = tmp_path / "s.csv"
    bad.write_text("speed_mps,launch_deg,azimuth_deg,spin_rpm,axis_tilt_deg\n"
                   "26,15,-3,700,95\nfast,15,-3,700,95\n24,14,-2,650,92\n")
    profile = tmp_path / "me.json"
    out = run("session", str(bad), "--player", "academy", "--calibrate", str(profile),
              "--export-csv", str(tmp_path / "out.csv"))
    assert out.returncode == 0, out.stderr
    assert "line 3: skipped: column 'speed_mps' is not a number" in out.stderr  # a warning
    assert "to his optimum:" in out.stdout and "session      2 kicks" in out.stdout
    assert "cm from the target" in out.stdout and " miss " not in out.stdout
    from physics.player import load_player

    me = load_player(str(profile))
    assert me.scatter.speed_mps == pytest.approx(1.4142, abs=1e-3)  # sd of 26 and 24
    assert (tmp_path / "out.csv").read_text().startswith("line,label,speed_mps")
    missing = run("session", str(tmp_path / "nowhere.csv"))
    assert missing.returncode == 2 and "cannot read session file" in missing.stderr


def test_forgiving_solve_from_the_command_line():
    out = run("solve", "--player", "academy", "--objective", "forgiving", "--json", timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["robustness"]["p_goal"] > data["needle"]["robustness"]["p_goal"]
    refused = run("solve", "--objective", "forgiving")
    assert refused.returncode == 2 and "needs --player" in refused.stderr
