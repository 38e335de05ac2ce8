"""The inverse solvers: the paper's GA as written, the default method's outcome,
and the engine's callback, cancel and budgets."""

import json
import subprocess
import sys
import threading

import numpy as np
import pytest

from physics.atmosphere import Conditions
from physics.flight import simulate
from physics.scenario import GASettings, Wall, load
from physics.solvers import SolverError, make_optimizer, solve
from physics.solvers.paper_ga import PaperGA

PAPER = load("paper")
DEFAULT = load("default")
PAPER_PI = 0.1158


def test_paper_ga_is_deterministic_and_keeps_its_parents():
    a = solve(PAPER, "paper", seed=4, generations=60)
    b = solve(PAPER, "paper", seed=4, generations=60)
    assert np.array_equal(a.kick.genes(), b.kick.genes()) and a.cost == b.cost
    ga = PAPER.ga
    # Parents are not flown again: S at each (re)start, K + M in other generations.
    restarts = 1 + (60 - 1) // ga.refocus_every
    expected = restarts * ga.population + (60 - restarts) * (ga.children + ga.new)
    assert a.evaluations == expected
    # The best-so-far never gets worse.
    assert np.all(np.diff(a.history_best) <= 0)


def test_paper_ga_mates_nearest_pairs_inside_their_box():
    ga = PaperGA(PAPER.search.bounds(), PAPER.ga, np.random.default_rng(0))
    first = ga.ask()
    from physics.flight import fly_population

    ga.tell(first, fly_population(PAPER.params(), first))
    nxt = ga.ask()
    children, new = nxt[: ga.ga.children], nxt[ga.ga.children:]
    assert len(new) == ga.ga.new
    for c in range(0, ga.ga.children, 2):
        a, b = ga.parents[c], ga.parents[c + 1]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        for child in children[c: c + 2]:  # eqs. (4.3)-(4.4): per-component convex mixes
            assert np.all(child >= lo - 1e-12) and np.all(child <= hi + 1e-12)


def test_paper_ga_refocus_shrinks_the_interval_about_the_best():
    ga = PaperGA(PAPER.search.bounds(), PAPER.ga, np.random.default_rng(1))
    from physics.flight import fly_population

    for _ in range(PAPER.ga.refocus_every):
        genes = ga.ask()
        ga.tell(genes, fly_population(PAPER.params(), genes))
    width0 = np.diff(PAPER.search.bounds(), axis=1).ravel()
    width1 = np.diff(ga.interval, axis=1).ravel()
    assert np.all(width1 <= 0.5 * width0 + 1e-12)
    assert np.all(ga.interval[:, 0] <= ga.best.genes) and np.all(ga.best.genes <= ga.interval[:, 1])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_default_method_scores_on_the_paper_scenario(seed):
    r = solve(PAPER, "default", seed=seed)
    assert r.outcome == "goal" and r.cost <= 1e-3
    assert r.evaluations <= 12000
    again = simulate(PAPER, r.kick)
    assert again.outcome == r.outcome and again.cost == r.cost


VARIANTS = {
    "default": DEFAULT,
    "paper-sphere-wind": PAPER.replace(contact="sphere", wind_mps=(2.0, 3.0, 0.0),
                                       ball_position_m=(10.0, 20.0, 0.11)),
    # No keeper: the target is where he would stand; this tests the solver's reach.
    "left-side-25m": DEFAULT.replace(ball_position_m=(20.0, 15.0, 0.11), target_m=(0, 3.0, 1.9),
                                     wall=Wall((13.0, 9.6), 2.2, 0.4, 1.85), keeper=None),
    "default-la-paz": DEFAULT.with_conditions(Conditions(3637.0, 12.0, 0.4)),
    "default-paper-aero": DEFAULT.replace(aero="paper"),
}


@pytest.mark.parametrize("name", VARIANTS)
def test_default_method_scores_on_other_scenarios(name):
    s = VARIANTS[name]
    for seed in (0, 1):
        r = solve(s, "default", seed=seed)
        assert r.outcome == "goal" and r.cost <= 1e-3, (name, seed, r.cost, r.outcome)


@pytest.mark.parametrize("name", ["default", "left-side-25m", "paper-sphere-wind"])
def test_default_method_finds_a_kick_a_foot_can_strike(name):
    """The strikeable finish (physics/solvers/default.py): the converged kick's rifle
    spin is taken out and the kick polished again, so the strike instruction, which
    cannot give rifle spin, describes the whole spin. Where no such kick reaches the
    target (some paper-model kicks need the rifle part's lift), the scoring kick is
    kept and the stop reasons say so. The paper's GA keeps its own free axis."""
    from physics.kick import strike, to_launch_terms

    s = VARIANTS[name]
    finished = []
    for seed in (0, 1, 2):
        r = solve(s, "default", seed=seed)
        assert r.outcome == "goal" and r.cost <= 1e-3
        rifle_deg = to_launch_terms(r.kick, s.ball_position_m, s.target_m).rifle_deg
        st = strike(r.kick, s.ball_radius_m)
        if r.stop_reasons.get("strikeable"):
            finished.append(seed)
            assert abs(rifle_deg) < 1e-6, (seed, rifle_deg)
            assert abs(st.rifle_spin_rad_s) < 1e-6 * r.kick.spin_rad_s + 1e-9
            assert "rifle" not in st.instruction
        else:
            assert r.stop_reasons.get("rifle_spin_kept") and abs(rifle_deg) > 1e-3
    if s.aero == "measured":  # where rifle spin buys no lift, the finish always lands
        assert finished == [0, 1, 2]
    assert finished  # and it lands on the paper's model too, most of the time
    ga = solve(PAPER, "paper", seed=0)
    assert abs(to_launch_terms(ga.kick, PAPER.ball_position_m, PAPER.target_m).rifle_deg) > 1.0


def test_callback_streams_every_generation_with_the_trajectory_on_request():
    seen = []
    r = solve(PAPER, "default", seed=0, callback=seen.append, want_trajectory=lambda: True)
    assert len(seen) == r.generations
    assert [p.generation for p in seen] == list(range(1, r.generations + 1))
    assert all(b.evaluations > a.evaluations for a, b in zip(seen, seen[1:], strict=False))
    # The best so far only improves, until the strikeable finish may swap in a kick
    # with no rifle spin that also converged (its miss, too, far below a micrometre).
    before = seen[:-1]
    assert all(b.best_cost <= a.best_cost for a, b in zip(before, before[1:], strict=False))
    assert r.stop_reasons.get("strikeable") or seen[-1].best_cost <= seen[-2].best_cost
    assert seen[-1].best_cost <= 1e-4
    last = seen[-1]
    assert last.trajectory is not None and last.trajectory.cost == pytest.approx(last.best_cost)


def test_cancel_from_another_thread_stops_within_a_generation():
    cancel = threading.Event()
    gens = []

    def on_progress(p):
        gens.append(p.generation)
        if p.generation == 5:
            threading.Thread(target=cancel.set).start()
            threading.Event().wait(0.05)  # let the other thread set it

    r = solve(PAPER, "paper", seed=0, callback=on_progress, cancel=cancel)
    assert r.stop_reasons.get("cancelled") is True
    assert r.generations <= 6


def test_time_budget_and_target_cost_stop_the_run():
    r = solve(PAPER, "paper", seed=0, time_budget_s=0.01)
    assert "time_budget_s" in r.stop_reasons and r.generations < 500
    r = solve(PAPER, "default", seed=0, target_cost=1.0)
    assert "target_cost" in r.stop_reasons and r.cost <= 1.0


@pytest.mark.parametrize("settings, words", [
    (GASettings(population=24, parents=30, children=30, new=0), "parents K"),
    (GASettings(population=24, parents=6, children=6, new=-1), "new strings M"),
    (GASettings(population=24, parents=6, children=6, new=10), "must equal S"),
    (GASettings(generations=0), "generations"),
])
def test_impossible_ga_settings_name_the_setting(settings, words):
    with pytest.raises(SolverError, match=words):
        PaperGA(PAPER.search.bounds(), settings, np.random.default_rng(0))


def test_bad_ranges_and_arguments_name_the_setting():
    bounds = PAPER.search.bounds()
    bounds[0] = [70, 30]
    with pytest.raises(SolverError, match="speed is inverted"):
        make_optimizer("default", PAPER, 0, bounds)
    with pytest.raises(SolverError, match="method"):
        make_optimizer("annealing", PAPER, 0)
    with pytest.raises(SolverError, match="seed"):
        make_optimizer("paper", PAPER, -1)
    with pytest.raises(SolverError, match="generations"):
        solve(PAPER, "paper", generations=0)


def test_a_scenario_with_no_scoring_kick_ends_with_the_best_miss():
    # A 4 m wall just in front of the line, wider than the goal: nothing gets over
    # it and back under the bar within half a metre.
    blocked = PAPER.replace(wall=Wall((0.4, 0.0), 20.0, 0.5, 4.0, yaw_deg=0.0))
    for method in ("paper", "default"):
        r = solve(blocked, method, seed=0)
        assert r.outcome != "goal" and not r.scored
        assert r.evaluations <= 12000


def test_cli_solve_json_flies_again_the_same():
    out = subprocess.run([sys.executable, "-m", "app.cli", "solve", "--scenario", "paper",
                          "--seed", "2", "--json"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("kick", "cost", "outcome", "evaluations", "solve_s"):
        assert key in data
    assert data["outcome"] == "goal" and data["cost"] <= PAPER_PI
    kick = ",".join(repr(x) for x in data["kick"])
    sim = subprocess.run([sys.executable, "-m", "app.cli", "simulate", "--scenario", "paper",
                          "--kick", kick, "--json"], capture_output=True, text=True, timeout=300)
    again = json.loads(sim.stdout)
    assert again["outcome"] == data["outcome"] and again["cost"] == data["cost"]


def test_cli_solve_text_says_when_nothing_scores(tmp_path):
    data = json.loads(open("assets/scenarios/paper.json").read())
    data["wall"] = {"center": [0.4, 0.0], "width": 20.0, "height": 4.0, "thickness": 0.5,
                    "yaw_deg": 0.0}
    path = tmp_path / "blocked.json"
    path.write_text(json.dumps(data))
    out = subprocess.run([sys.executable, "-m", "app.cli", "solve", "--scenario", str(path),
                          "--generations", "20"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0
    assert "no scoring kick found" in out.stdout
