"""The typer application that every CLI module registers its verbs on."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="mrscore",
    help=(
        "Benchmark multi-robot exploration: validate setups, run the reference simulator, "
        "score foreign logs, report and publish results."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _root() -> None:
    # A callback keeps ``mrscore`` a group of verbs even when only the one verb asked for is
    # registered (typer would otherwise run a lone command without its name).
    pass
