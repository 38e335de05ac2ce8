"""The house (docs/architecture.md): the import graph of app/ and physics/, read with
`ast`, has no cycle and no module importing a layer above its own; no folder mixes
the command line with the GUI; viser's private names appear in one file."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# Lowest first. A module may import its own layer or any below; the first prefix
# that matches a module's dotted name gives its layer.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("physics.core",),
    ("physics",),  # the model: scenario, ball, keeper, kick, flight, chance, limits, pitch
    ("physics.solvers", "physics.measure"),
    ("physics.realism",),
    ("physics.coaching",),
    ("physics.club",),
    ("app.web",),
    ("app.gui",),
    ("app.gui.panels",),
    ("app.gui.main",),
    ("app.cli",),
)

VISER_PRIVATE = re.compile(
    r"_websock_server|_websock_connection|_incoming_handlers|viser\._messages|"
    r"from viser import _messages|\._impl\b|_gui_input_handle_from_uuid|"
    r"_handle_from_transform_controls_name|_current_file_upload_states|"
    r"_live_connections|_background_event_loop")
VISER_DOOR = "app/web/viser_internals.py"


def modules() -> dict[str, Path]:
    out = {}
    for top in ("app", "physics"):
        for path in (ROOT / top).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def imports_of(path: Path, known: dict[str, Path]) -> set[str]:
    """The app/physics modules a file imports, at the top or inside a function."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        found.update(n for n in names if n in known)
    return found


def graph() -> dict[str, set[str]]:
    known = modules()
    # A package's __init__ that only re-exports is its own module; importing
    # `physics` for __version__ is importing the model's layer.
    return {m: imports_of(p, known) - {m} for m, p in known.items()}


def layer_of(module: str) -> int:
    best, rank = -1, -1
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank >= 0, f"{module} is in no layer of tests/test_architecture.py"
    return rank


def test_no_module_imports_a_layer_above_its_own():
    g = graph()
    upward = sorted(f"{m} (layer {layer_of(m)}) imports {d} (layer {layer_of(d)})"
                    for m, deps in g.items() for d in deps
                    if layer_of(d) > layer_of(m) and not m.endswith("__init__"))
    assert upward == []


def test_the_import_graph_has_no_cycle():
    g = graph()
    # Package __init__ files import their own submodules to re-export them; a
    # submodule importing its package is then no real circle, so packages go.
    pkgs = {m for m, p in modules().items() if p.name == "__init__.py"}
    edges = {m: {d for d in deps if d not in pkgs} for m, deps in g.items() if m not in pkgs}
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(edges.get(m, ())):
            if state.get(d) == 1:
                cycles.append(path[path.index(d):] + [d] if d in path else [m, d])
            elif d not in state:
                visit(d, path + [d])
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_the_checker_finds_an_upward_import_and_a_cycle(tmp_path):
    """The two tests above can fail: a model module importing the GUI is upward, and
    a circle of two is a cycle."""
    assert layer_of("physics.scenario") < layer_of("app.gui.worker")
    assert layer_of("physics.core.kernels") < layer_of("physics.kick")
    assert layer_of("app.gui.panels.air") > layer_of("app.gui.view")
    src = tmp_path / "m.py"
    src.write_text("from app.gui import worker\nimport physics.kick\n")
    assert imports_of(src, {"app.gui.worker": src, "app.gui": src, "physics.kick": src}) \
        == {"app.gui", "app.gui.worker", "physics.kick"}


def test_no_folder_mixes_the_command_line_with_the_gui():
    for folder in sorted({p.parent for p in modules().values()}):
        texts = {p.name: p.read_text() for p in folder.glob("*.py")}
        parses = {n for n, t in texts.items() if re.search(r"\bimport argparse\b", t)}
        builds = {n for n, t in texts.items() if re.search(r"\bimport viser\b", t)}
        rel = folder.relative_to(ROOT).as_posix()
        if rel.startswith("app/cli"):
            assert builds <= {"serve.py"}, f"{rel} builds a GUI: {sorted(builds)}"
        else:
            assert not (parses and builds), f"{rel} mixes {sorted(parses)} with {sorted(builds)}"
    assert sorted(p.name for p in (ROOT / "app").glob("*.py")) == ["__init__.py"]


@pytest.mark.parametrize("top", ["app", "physics"])
def test_viser_private_names_appear_in_one_file(top):
    touching = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / top).rglob("*.py")
                      if VISER_PRIVATE.search(p.read_text()))
    assert touching == ([VISER_DOOR] if top == "app" else [])


def test_the_laws_of_the_game_are_written_once():
    """The pitch's numbers (Law 1, Law 13) as literals only in physics/pitch.py; every
    other file reads them from there (34.0 m/s is also a start speed in
    physics/measure/fit.py, not half a pitch)."""
    import tokenize

    laws = {"16.5", "20.16", "40.32", "9.15", "9.16", "3.66", "7.32", "2.44", "52.5"}
    found = []
    for top in ("app", "physics"):
        for path in sorted((ROOT / top).rglob("*.py")):
            if path == ROOT / "physics" / "pitch.py":
                continue
            with open(path) as f:
                found += [f"{path.relative_to(ROOT)}:{t.start[0]} {t.string}"
                          for t in tokenize.generate_tokens(f.readline)
                          if t.type == tokenize.NUMBER and t.string in laws]
    assert found == []


def writes_into_a_view(source: str) -> list[int]:
    """Lines that assign an attribute reached through a `.view` (`self.worker.view.note
    = handle`): a panel patching the view after it is built."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AugAssign | ast.AnnAssign)
                   else [])
        for target in targets:
            chain = target.value if isinstance(target, ast.Attribute) else None
            while isinstance(chain, ast.Attribute):
                if chain.attr == "view":
                    lines.append(node.lineno)
                    break
                chain = chain.value
    return lines


def test_no_panel_writes_into_the_view():
    """The view is handed every panel place once, by View.connect in app/gui/main.py;
    a panel that set `worker.view.X` itself would be built in a hidden order."""
    assert writes_into_a_view("self.worker.view.demo_note = note\n") == [1]  # it can fail
    assert writes_into_a_view("self.view_note = note\nview.show(1)\n") == []
    found = {str(p.relative_to(ROOT)): lines
             for p in sorted((ROOT / "app" / "gui" / "panels").glob("*.py"))
             if (lines := writes_into_a_view(p.read_text(encoding="utf-8")))}
    assert not found, f"panels write into the view: {found}"
