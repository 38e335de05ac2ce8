"""The registry of search methods and objectives (scipy's `solve_ivp` METHODS is
the model): a name, what it is, and where its class lives. The names cost nothing to
import (the command line's --method and --objective choices, the app's dropdowns);
a class is loaded when a solve asks for it. A new method is one entry here and a
class with `for_scenario(bounds, scenario, rng)` and the ask/tell protocol
(physics/solvers/engine.py's Optimizer).
"""

from __future__ import annotations

import importlib

# name: (module, class, what it is)
METHODS: dict[str, tuple[str, str, str]] = {
    "default": ("physics.solvers.default", "DefaultSolver",
                "the project's solver: a targeted start, then CMA-ES (docs/solver.md)"),
    "paper": ("physics.solvers.paper_ga", "PaperGA",
              "the paper's genetic algorithm, eq. (4.6)-(4.8), as published"),
}
# name: what it finds (physics/solvers/objectives.py, physics/solvers/forgiving.py)
OBJECTIVES: dict[str, str] = {
    "needle": "the kick that hits the target (eq. 4.1)",
    "forgiving": "the kick most likely to score under a player's scatter",
}


def method_class(name: str) -> type:
    """The optimizer class registered under `name` (a KeyError names the known ones)."""
    try:
        module, cls, _ = METHODS[name]
    except KeyError:
        raise KeyError(f"no method {name!r}; known: {', '.join(METHODS)}") from None
    return getattr(importlib.import_module(module), cls)
