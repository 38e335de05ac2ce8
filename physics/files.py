"""Where the shipped JSON files live, and the one reader for "a shipped name or a
path" used by scenarios, players and keepers."""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from typing import Any

# The wheel installs the top-level assets/ folder as the package `physics.assets`
# (pyproject.toml maps it with package-dir); an editable install maps the same name to
# the checkout's assets/. Run from a checkout with no install at all (PYTHONPATH=.),
# there is no such package, and the folder beside physics/ is the one.
ASSETS_PACKAGE = "physics.assets"
_SOURCE_TREE_ASSETS = Path(__file__).resolve().parent.parent / "assets"


def assets_dir() -> Path:
    """The shipped data's folder, through importlib.resources (a wheel or an editable
    install alike). Where the physics package imported is a source tree whose assets/ is
    not the one found (no install, or another tree installed editable), that tree's own
    folder wins: its data belongs with its code."""
    try:
        found: Path | None = Path(str(importlib.resources.files(ASSETS_PACKAGE)))
    except ModuleNotFoundError:
        found = None
    if (_SOURCE_TREE_ASSETS / "__init__.py").is_file() and (
            found is None or found.resolve() != _SOURCE_TREE_ASSETS):
        return _SOURCE_TREE_ASSETS
    if found is None:
        raise RuntimeError(f"freekick's shipped data ({ASSETS_PACKAGE}) is not installed: "
                           "reinstall freekick")
    return found


ASSETS_DIR = assets_dir()
# The shipped folders, one home: light to import (the command line lists their names
# in its help before it loads any model).
SCENARIOS_DIR = ASSETS_DIR / "scenarios"
PLAYERS_DIR = ASSETS_DIR / "players"
KEEPERS_DIR = ASSETS_DIR / "keepers"
BALLS_DIR = ASSETS_DIR / "balls"
REALISM_DIR = ASSETS_DIR / "realism"
VALIDATION_DIR = ASSETS_DIR / "validation"
DEFAULT_SCENARIO = "default"


def shipped(directory: Path) -> list[str]:
    return sorted(p.stem for p in directory.glob("*.json"))


def read_named_json(directory: Path, name_or_path: str, kind: str,
                    error: type[ValueError], known: list[str]) -> tuple[Any, Path]:
    """JSON of a shipped file by name (directory/NAME.json), else of a path, read
    with physics.schema's caps (size, depth, BOM); the errors name the file."""
    from physics.schema import read_named

    return read_named(directory, name_or_path, kind, error, known)
