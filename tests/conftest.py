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


# The quick tier (`python -m pytest -m quick`, README): every test but the browser's and
# those of the files below, the suite's slow end (the wheel built and installed, the
# fuzzing, the atlas on Dask, the measured clips, the apps driven end to end through
# raw websockets for minutes). Chosen from a full run's `--durations=0` (docs/app.md,
# *Tests*): these files took 367 of its 1,174 s, the browser's 639 s.
SLOW_FILES = frozenset({
    "test_packaging.py", "test_fuzz.py", "test_atlas.py", "test_atlas_app.py",
    "test_measure.py", "test_inputs_app.py", "test_access_code.py", "test_quiet_server.py",
    "test_atlas_cluster.py",
    "test_measure_outside.py",  # five 720p H.264 clips rendered and measured, about 60 s
})


# And the tests of the other files that took 1.5 s or more in that run (with their
# parameters), about a third of the rest's time.
SLOW_TESTS = frozenset({
    "tests/test_atlas_squad.py::test_a_killed_squad_run_resumes_to_the_same_tables",
    "tests/test_atlas_squad.py::test_a_scheduler_that_cannot_be_reached_is_one_line_before_any_folder",
    "tests/test_kernels.py::test_euler_reproduces_an_independent_implementation",
    "tests/test_realism.py::test_calibrate_finds_a_taker_who_scores_tighter_than_one_who_misses",
    "tests/test_cli.py::test_forgiving_solve_from_the_command_line",
    "tests/test_cli.py::test_bad_input_is_one_line_and_exit_2",
    "tests/test_cli.py::test_serve_binds_localhost_refuses_a_taken_port_and_stops_on_ctrl_c",
    "tests/test_control_variate.py::test_the_forgiving_kick_beats_the_needle_and_a_reference_from_the_old_search",
    "tests/test_app.py::test_a_player_gets_the_chance_of_scoring_and_the_forgiving_kick",
    "tests/test_squad_app.py::test_two_screens_adding_kicks_at_once_both_land_and_a_solve_is_saved",
    "tests/test_keeper.py::test_cli_keeper_flag_and_json",
    "tests/test_keeper.py::test_the_forgiving_kick_does_not_aim_at_the_keeper",
    "tests/test_kernels.py::test_rk4_goal_line_crossing_within_1mm_of_dop853",
    "tests/test_db_faults.py::test_the_app_keeps_unsaved_kicks_and_saves_them_when_there_is_room",
    "tests/test_formats.py::test_the_cli_reads_its_own_export_back",
    "tests/test_db_faults.py::test_a_kill_during_writes_leaves_only_whole_sessions",
    "tests/test_validation.py::test_bad_balls_and_fits_on_the_cli_are_one_line_exit_2",
    "tests/test_validation.py::test_calibrate_ball_from_the_cli_writes_a_ball_the_commands_fly",
    "tests/test_cli.py::test_air_flags_change_the_flight_as_the_api_does",
    "tests/test_control_variate.py::test_its_interval_covers_and_is_narrower_than_plain_at_the_same_flights",
    "tests/test_aero.py::test_measured_drag_is_continuous_through_the_crisis_and_in_spin",
    "tests/test_cli.py::test_session_command_flies_reports_and_calibrates",
    "tests/test_control_variate.py::test_the_estimate_agrees_with_plain_monte_carlo_within_its_interval",
    "tests/test_cli.py::test_robustness_json_matches_the_api",
    "tests/test_keeper_app.py::test_a_kick_at_the_keeper_is_saved_and_the_ball_stops_in_his_hands",
    "tests/test_squad_app.py::test_sigkill_mid_upload_loses_nothing_committed_and_leaves_no_half_session",
    "tests/test_db_faults.py::test_a_locked_database_keeps_the_kick_and_save_again_lands_it",
    "tests/test_hardening.py::test_uploads_are_bounded_and_clear_frees_the_session",
    "tests/test_cli.py::test_simulate_integrator_flag_changes_the_scheme",
    "tests/test_cli_imports.py::test_a_solve_loads_only_the_solver",
    "tests/test_squad_app.py::test_sessions_and_a_calibration_survive_a_restart",
    "tests/test_realism.py::test_predict_refuses_a_file_it_cannot_use_in_one_line",
    "tests/test_robustness.py::test_the_forgiving_kick_scores_more_often_than_the_needle",
})


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in SLOW_FILES or item.get_closest_marker("browser") is not None:
            continue
        if item.nodeid.split("[")[0] in SLOW_TESTS:
            continue
        item.add_marker(pytest.mark.quick)
