"""The command line, `freekick`: one module per command (Dask's `distributed/cli/`
is the model), what they share in `common.py`, the dispatcher in `main.py`."""

from app.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
