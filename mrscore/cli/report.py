"""``mrscore report``: a self-contained HTML report of a run, a sweep or a results table."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from mrscore.cli.app import app


@app.command("report")
def report_command(
    results: Annotated[
        list[Path],
        typer.Argument(
            metavar="RESULTS",
            help="A run folder (runs/<id>), a sweep folder of 'mrscore run' or a results "
            ".parquet file; or several sweep folders and results files, reported as one "
            "(then --out is required).",
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Folder to write report.html into; default next to RESULTS "
                     "(required with several)."),
    ] = None,
    run_pages: Annotated[
        bool,
        typer.Option("--run-pages", help="For a sweep, also write one page per run (runs/)."),
    ] = False,
) -> None:
    """Write report.html (figures, tables with CSV/Markdown/LaTeX export) and print its path."""
    from mrscore.report import build_report

    path = build_report(results, out, progress=True, run_pages=run_pages)
    typer.echo(str(path))
