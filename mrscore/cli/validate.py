"""``mrscore validate`` and ``mrscore spec schemas``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from mrscore.cli.app import app

if TYPE_CHECKING:
    from rich.console import Console

    from mrscore.spec.problems import Problem

spec_app = typer.Typer(
    name="spec",
    help="The file formats: JSON Schemas generated from the models.",
    no_args_is_help=True,
)
app.add_typer(spec_app, name="spec")

_STYLE = {"error": "bold red", "warning": "yellow", "info": "dim"}


def print_problem(console: Console, p: Problem) -> None:
    """One problem as one line: ``severity: file: field = value: message; fix``."""
    console.print(
        f"{p.severity}: {p.line()}",
        style=_STYLE[p.severity],
        markup=False,
        highlight=False,
        soft_wrap=True,
    )


@app.command("validate")
def validate_command(
    paths: Annotated[
        list[Path],
        typer.Argument(
            help="Setup, sweep, geometry, adapter profile and map_server map files; RunLog "
            "folders; bundle folders, .zip and .tar.gz files; or folders to search "
            "recursively.",
            # Unreadable paths are problems of the report (one line, exit 1), not usage errors.
            readable=False,
        ),
    ],
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the problems as a JSON list.")
    ] = False,
    strict: Annotated[bool, typer.Option("--strict", help="Treat warnings as errors.")] = False,
) -> None:
    """Check files against the spec and lint them; exit 1 when any error is found."""
    # Imported here so that registering the verb does not load the models and the lints.
    from rich.console import Console

    from mrscore.validate.core import validate_paths

    report = validate_paths(paths, strict=strict)
    if as_json:
        typer.echo(json.dumps(report.to_json(), indent=2, ensure_ascii=False))
    else:
        console = Console()
        for p in report.problems:
            print_problem(console, p)
        console.print(report.summary(), markup=False, highlight=False, soft_wrap=True)
    if not report.ok:
        raise typer.Exit(code=1)


@spec_app.command("schemas")
def schemas_command(
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Folder of the schemas (default: the package's spec/v1)."),
    ] = None,
    check: Annotated[
        bool,
        typer.Option("--check", help="Only compare the files with the models; exit 1 on drift."),
    ] = False,
) -> None:
    """Write (or check) the JSON Schema of every kind, generated from the models."""
    from rich.console import Console

    from mrscore.spec.schema import check_schemas, default_schema_dir, write_schemas

    folder = out if out is not None else default_schema_dir()
    statuses = check_schemas(folder) if check else write_schemas(folder)
    console = Console()
    drift = False
    for s in statuses:
        if s.state == "unavailable":
            line = f"{s.kind}: skipped ({s.detail})"
        elif s.state == "ok":
            line = f"{s.kind}: {'up to date' if check else 'written'} {s.path}"
        else:
            drift = True
            line = f"{s.kind}: {s.state} {s.path}; {s.detail}"
        console.print(line, markup=False, highlight=False, soft_wrap=True)
    if drift:
        raise typer.Exit(code=1)
