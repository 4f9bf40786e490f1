"""The ``mrscore`` command line. Each verb parses its arguments and calls one library function.

Errors derived from :class:`mrscore.errors.MrscoreError` are printed as one line on stderr with
exit code 1; anything else is a bug and shows its traceback.
"""

from __future__ import annotations

import importlib
import sys

from mrscore.cli.app import app
from mrscore.errors import MrscoreError

#: CLI modules, each registering its verbs on :data:`app` when imported.
_VERB_MODULES = ("validate", "setups", "score", "run", "report", "leaderboard")


def _load_verbs() -> None:
    for name in _VERB_MODULES:
        try:
            importlib.import_module(f"mrscore.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"mrscore.cli.{name}":
                raise


def main() -> None:
    """Entry point of the ``mrscore`` console script."""
    _load_verbs()
    try:
        app()
    except MrscoreError as exc:
        print(f"mrscore: error: {exc}", file=sys.stderr)
        sys.exit(1)


__all__ = ["app", "main"]
