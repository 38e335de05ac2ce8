"""Search and objectives: the solve pipeline (pipeline.py), its engine (engine.py),
the methods' registry (methods.py), the default method (default.py, cmaes.py), the
paper's GA (paper_ga.py), the objectives (objectives.py, forgiving.py).

This file only re-exports, and lazily (PEP 562): `from physics.solvers import
METHODS` costs no kernel, `from physics.solvers import solve` loads the pipeline.
"""

from __future__ import annotations

import importlib
from typing import Any

from physics.solvers.methods import METHODS, OBJECTIVES

_HOMES = {
    "solve": "pipeline", "budget_for": "pipeline", "make_optimizer": "pipeline",
    "REPORT_COPIES": "pipeline", "REPORT_ESTIMATOR": "pipeline", "REPORT_SEED_OFFSET": "pipeline",
    "FORGIVING_SAMPLES": "pipeline", "NEEDLE_SHARE": "pipeline",
    "Budget": "engine", "Progress": "engine", "Result": "engine", "SolverError": "engine",
}

__all__ = ["METHODS", "OBJECTIVES", *_HOMES]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'physics.solvers' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"physics.solvers.{home}"), name)
    globals()[name] = value  # the next lookup is a plain one
    return value
