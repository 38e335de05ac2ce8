"""Each command imports only what it uses (issue 19's item 4, issue 20's house):
`freekick --help` loads no numpy or numba, `freekick solve` none of the atlas,
Dask, matplotlib or viser, and no command module imports another."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

from app.cli.main import COMMANDS

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "app" / "cli"
HEAVY = ("numpy", "numba", "scipy", "dask", "distributed", "matplotlib", "viser", "cv2")


def loaded_after(code: str) -> list[str]:
    """The top-level packages in sys.modules after running code in a fresh process."""
    probe = (f"{code}\nimport sys, json\n"
             "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         cwd=ROOT, timeout=600, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_the_help_loads_no_numerics():
    loaded = loaded_after("from app.cli.main import build_parser\n"
                          "build_parser().format_help()")
    assert [m for m in HEAVY if m in loaded] == []


def test_a_solve_loads_only_the_solver():
    loaded = loaded_after("import contextlib, io\nfrom app.cli.main import main\n"
                          "with contextlib.redirect_stdout(io.StringIO()):\n"
                          "    assert main(['solve', '--json', '--generations', '3']) == 0")
    assert "numba" in loaded  # it did solve
    # numba itself loads scipy.linalg's BLAS when its CPU target starts
    # (numba/np/arraymath.py, _HAVE_BLAS), so scipy is not among the forbidden.
    assert [m for m in ("dask", "distributed", "matplotlib", "viser", "cv2") if m in loaded] == []


def test_no_command_imports_another():
    commands = {f"app.cli.{name}" for name in COMMANDS}
    for path in sorted(CLI.glob("*.py")):
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
        mine = f"app.cli.{path.stem}"
        others = sorted((found & commands) - {mine})
        if path.stem in ("main", "__init__", "__main__"):
            continue  # the dispatcher loads them all by name
        assert others == [], f"{path.name} imports {others}"


def test_every_command_module_has_a_parser_and_sets_run():
    from app.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, command in sub.choices.items():
        assert callable(command.get_default("run")) or command._subparsers is not None, name
