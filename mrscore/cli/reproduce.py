"""``mrscore reproduce``: the benchmark paper's findings F1–F5 checked on a sweep's results."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from mrscore.cli.app import app


@app.command("reproduce")
def reproduce_command(
    results: Annotated[
        Path,
        typer.Argument(
            metavar="RESULTS",
            help="A sweep folder of 'mrscore run' (its results.parquet and, for F5, its run "
            "folders) or a results .parquet file.",
        ),
    ],
    alpha: Annotated[
        float, typer.Option("--alpha", help="Significance level of every test.", min=1e-6, max=0.5)
    ] = 0.05,
    seed: Annotated[int, typer.Option("--seed", help="Seed of F3's bootstrap.")] = 0,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the verdicts as JSON instead of text.")
    ] = False,
) -> None:
    """Print, for each of the paper's findings (F1–F5, docs/reproduction.md), its test, the
    statistic and whether it holds on RESULTS."""
    from rich.console import Console
    from rich.progress import Progress

    from mrscore.errors import SpecError, problem
    from mrscore.scoring.results import read_results
    from mrscore.stats.reproduction import check_findings, run_outcomes

    if results.is_dir():
        table_path = results / "results.parquet"
        runs_dir: Path | None = results / "runs"
        if not table_path.is_file():
            raise SpecError(
                problem(
                    results, None, None, "holds no results.parquet",
                    "give a sweep folder written by 'mrscore run', or a results file",
                )
            )  # fmt: skip
    else:
        table_path, runs_dir = results, None
    table = read_results(table_path)
    console = Console(stderr=True)
    with Progress(console=console, transient=True, disable=as_json) as bar:
        task = bar.add_task("reading maps for F5", total=None)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        verdicts = check_findings(
            table, runs_dir=runs_dir, alpha=alpha, seed=seed, progress=progress
        )
    outcomes = run_outcomes(table, runs_dir)
    if as_json:
        doc = {"runs": outcomes, "findings": [v.as_dict() for v in verdicts]}
        typer.echo(json.dumps(doc, indent=2, ensure_ascii=False))
        return
    out = Console(highlight=False, soft_wrap=True)
    total = sum(outcomes.values())
    out.print(
        f"{total} runs: " + ", ".join(f"{n} {kind}" for kind, n in sorted(outcomes.items()))
    )
    colour = {True: "green", False: "red", None: "yellow"}
    for v in verdicts:
        out.print(f"[bold]{v.finding}[/bold] [{colour[v.holds]}]{v.label}[/]: {v.claim}")
        out.print(f"   test: {v.test}")
        out.print(f"   {v.statistic}")
        for line in v.details:
            out.print(f"     {line}")
