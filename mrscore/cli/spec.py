"""``mrscore spec conformance``: run the metric conformance suite against the installed scorer."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from mrscore.cli.validate import spec_app


@spec_app.command("conformance")
def conformance_command(
    case_dir: Annotated[
        Path | None,
        typer.Argument(
            help="A case folder, or a folder of cases (default: the suite shipped with mrscore)."
        ),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the results as one JSON document.")
    ] = False,
) -> None:
    """Score the conformance cases and compare with their hand-derived values.

    Prints one line per case (ok, or FAIL with the metric, the expected value and the one
    got) and exits 1 when any case fails.
    """
    from mrscore import __version__
    from mrscore.scoring.conformance import default_cases_dir, run_suite

    root = case_dir if case_dir is not None else default_cases_dir()
    results = run_suite(root)
    failed = [r for r in results if not r.ok]
    if as_json:
        doc = {
            "mrscore": __version__,
            "cases_dir": str(root),
            "passed": len(results) - len(failed),
            "failed": len(failed),
            "cases": [r.to_json() for r in results],
        }
        typer.echo(json.dumps(doc, indent=2, ensure_ascii=False))
    else:
        for r in results:
            typer.echo(r.line())
        typer.echo(f"{len(results)} cases: {len(results) - len(failed)} ok, {len(failed)} failed")
    if failed:
        raise typer.Exit(code=1)
