"""The ``mrscore`` command line. Each verb parses its arguments and calls one library function.

Errors derived from :class:`mrscore.errors.MrscoreError` are printed as one line on stderr with
exit code 1; anything else is a bug and shows its traceback.

Start-up is kept short: :func:`main` registers only the module of the verb on the command line
(all of them for ``--help`` or an unknown verb), and every verb module imports its library
inside the command function.
"""

from __future__ import annotations

import atexit
import gc
import importlib
import sys

from mrscore.cli.app import app
from mrscore.errors import MrscoreError

#: CLI modules, each registering its verbs on :data:`app` when imported.
_VERB_MODULES = (
    "validate", "spec", "setups", "score", "run", "report", "reproduce", "leaderboard",
)  # fmt: skip

#: The module that registers each top-level verb (or group of verbs).
_MODULE_OF_VERB = {
    "leaderboard": "leaderboard",
    "report": "report",
    "reproduce": "reproduce",
    "run": "run",
    "score": "score",
    "setups": "setups",
    "spec": "spec",  # imports validate, which creates the group
    "validate": "validate",
}


def _load_module(name: str) -> None:
    try:
        importlib.import_module(f"mrscore.cli.{name}")
    except ModuleNotFoundError as exc:
        # A verb module missing from this installation drops its verb; a missing dependency
        # inside it is a real error.
        if exc.name != f"mrscore.cli.{name}":
            raise


def _load_verbs(argv: list[str] | None = None) -> None:
    """Register the verbs on :data:`app`: all of them, or with ``argv`` (the arguments after
    the program name) only the module of the verb that ``argv`` starts with, if it is a known
    one (the root command has no option but ``--help``, so the verb comes first)."""
    module = _MODULE_OF_VERB.get(argv[0]) if argv else None
    if module is not None:
        _load_module(module)
        return
    for name in _VERB_MODULES:
        _load_module(name)


def _skip_last_collection() -> None:
    """At exit, leave the objects that exist to the end of the process instead of letting
    the interpreter's last garbage collection walk them all (the libraries a command
    imports make that about 0.04 s); every file a command writes is closed before."""
    gc.freeze()


def main() -> None:
    """Entry point of the ``mrscore`` console script."""
    atexit.unregister(_skip_last_collection)  # once, however often main() is called
    atexit.register(_skip_last_collection)
    _load_verbs(sys.argv[1:])
    try:
        app()
    except MrscoreError as exc:
        print(f"mrscore: error: {exc}", file=sys.stderr)
        sys.exit(1)


__all__ = ["app", "main"]
