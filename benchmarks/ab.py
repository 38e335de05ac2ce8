"""A/B runs: the same benchmark against several code paths in one session.

    python benchmarks/SCRIPT.py --code /work/wt19base --code . [its own options]

`--code PATH` (repeatable) re-runs the calling script once per path (interleaved
over `--rounds`), each time in a subprocess whose PYTHONPATH and working folder are
that path, so `physics` and `app` come from it while the benchmark's own code is the
same for both. Without `--code` a script runs in this process on whatever
`physics` imports (PYTHONPATH, or the editable install).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

# The code before issue 20's house had these modules at other names; a benchmark run
# on such a checkout (--code) reaches them by the new names through these aliases.
OLD_LAYOUT = {
    "physics.chance": "physics.robustness",
    "physics.core.kernels": "physics.kernels",
    "physics.core.layout": "physics.layout",
    "physics.core.bounce": "physics.bounce",
    "physics.core.tracking": "physics.tracking",
    "physics.coaching.atlas": "physics.atlas",
    "physics.coaching.session": "physics.session",
    "physics.coaching.report": "physics.report",
}


def alias_old_layout() -> None:
    """On a checkout from before the house, make the new module names import the old
    modules (a no-op on the current layout)."""
    import importlib
    import importlib.util
    import os
    import types

    import physics

    # An editable install elsewhere may answer for a name this checkout lacks: only
    # a module inside this checkout's own physics/ counts.
    spec = importlib.util.find_spec("physics.chance")
    home = os.path.dirname(os.path.abspath(physics.__file__))
    if spec is not None and spec.origin and os.path.abspath(spec.origin).startswith(home):
        return
    for new, old in OLD_LAYOUT.items():
        module = importlib.import_module(old)
        parent, leaf = new.rsplit(".", 1)
        if parent not in sys.modules:
            sys.modules[parent] = types.ModuleType(parent)
            setattr(sys.modules["physics"], parent.split(".")[1], sys.modules[parent])
        sys.modules[new] = module
        setattr(sys.modules[parent], leaf, module)


alias_old_layout()


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--code", action="append", type=Path, default=None,
                    help="run against this code path (repeatable: A/B in one run)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="with --code: how many times to run each path, interleaved")


def reexec(args: argparse.Namespace, script: str) -> bool:
    """With --code: run `script` once per path and round, print each output under a
    header with the load average, and return True (the caller then exits)."""
    if not args.code:
        return False
    rest = strip_code(sys.argv[1:])
    for r in range(args.rounds):
        for code in args.code:
            code = code.resolve()
            env = dict(os.environ, PYTHONPATH=str(code))
            load = os.getloadavg()[0]
            print(f"=== {code} (round {r + 1}, load {load:.2f}) ===", flush=True)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, str(Path(script).resolve()), *rest], cwd=str(code),
                           env=env, check=False)
            print(f"=== {code}: {time.perf_counter() - t0:.1f} s ===", flush=True)
    return True


def strip_code(argv: list[str]) -> list[str]:
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a in ("--code", "--rounds"):
            skip = True
            continue
        if a.startswith(("--code=", "--rounds=")):
            continue
        out.append(a)
    return out
