"""``mrscore leaderboard pack | check | build``: submission bundles and the static site."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from mrscore.cli.app import app

leaderboard_app = typer.Typer(
    name="leaderboard",
    help="Pack, check and publish leaderboard submissions.",
    no_args_is_help=True,
)
app.add_typer(leaderboard_app, name="leaderboard")


@leaderboard_app.command("pack")
def pack_command(
    runs: Annotated[
        Path,
        typer.Argument(
            metavar="SOURCE",
            help="Output folder of 'mrscore run', or a runs file (YAML) listing foreign logs.",
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="Bundle to write: a folder, .zip or .tar.gz.")],
    algorithm: Annotated[str, typer.Option("--algorithm", help="Name of the submitted algorithm.")],
    version: Annotated[str, typer.Option("--version", help="Version of the algorithm.")],
    authors: Annotated[str, typer.Option("--authors", help='Authors, comma-separated: "A, B".')],
    link: Annotated[str | None, typer.Option("--link", help="Web page (http/https).")] = None,
    hardware: Annotated[
        str | None, typer.Option("--hardware", help="Hardware the runs ran on.")
    ] = None,
    description: Annotated[
        str | None, typer.Option("--description", help="A short description.")
    ] = None,
    select: Annotated[
        str | None,
        typer.Option("--select", help="Pack only the runs of this algorithm (explorer+merger)."),
    ] = None,
) -> None:
    """Pack runs and claimed scores with a SHA-256 manifest; print the bundle's path.

    SOURCE is the output of 'mrscore run' (RunLogs), or a runs file naming, per run, the
    setup and the files 'mrscore score' reads (maps, trajectory files, bags, a profile):
    the raw files are packed and the scores they give claimed (see docs/leaderboard.md).
    """
    from mrscore.leaderboard.pack import make_metadata, pack

    metadata = make_metadata(algorithm, version, authors, link=link, hardware=hardware,
                             description=description)
    typer.echo(str(pack(runs, out, metadata, select=select)))


@leaderboard_app.command("check")
def check_command(
    bundle: Annotated[Path, typer.Argument(metavar="BUNDLE", help="Folder, .zip or .tar.gz.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the machine-readable report.")]
    = False,
    min_runs: Annotated[
        int | None,
        typer.Option("--min-runs", help="Runs required per setup; default each setup's protocol."),
    ] = None,
) -> None:
    """Verify a bundle: hashes, files, setups, run counts, scores recomputed from raw logs.

    Exit code 0 when the bundle passes, 1 otherwise (one line per problem on stderr).
    """
    from mrscore.leaderboard.check import check_bundle

    report = check_bundle(bundle, min_runs=min_runs)
    if as_json:
        typer.echo(report.model_dump_json(indent=2))
    elif report.ok:
        # Foreign logs carry no seed: say how many runs the seed check did not cover.
        foreign = (f", {report.runs_foreign} of foreign logs: no seed" if report.runs_foreign
                   else "")
        typer.echo(f"{bundle}: ok ({report.runs} runs, {report.runs_rescored} rescored{foreign})")
    for p in report.problems if not as_json else ():
        print(f"{p.code}: {p.message}", file=sys.stderr)
    raise typer.Exit(0 if report.ok else 1)


@leaderboard_app.command("build")
def build_command(
    bundles: Annotated[list[Path], typer.Argument(metavar="BUNDLE...", help="Bundles to show.")],
    out: Annotated[Path, typer.Option("--out", help="Folder of the static site.")],
    baselines: Annotated[
        list[Path] | None,
        typer.Option(
            "--baselines",
            help="Results table of reference baselines shown as anchors (repeatable); default "
            "the baselines shipped with mrscore (the paper2015 and paper2015-testbed sweeps).",
        ),
    ] = None,
    no_baselines: Annotated[
        bool, typer.Option("--no-baselines", help="Show no baseline rows.")
    ] = False,
    min_runs: Annotated[
        int | None,
        typer.Option("--min-runs", help="Runs required per setup; default each setup's protocol."),
    ] = None,
) -> None:
    """Check the bundles and render the verified ones into a static site; print index.html.

    Refused bundles are listed with their problems on stderr (exit code 1) and on the site.
    """
    from mrscore.leaderboard.site import build_site, read_site, shipped_baselines

    tables = baselines if baselines else shipped_baselines()
    index = build_site(
        bundles, out, include_baselines=not no_baselines, baselines=tables, min_runs=min_runs
    )
    typer.echo(str(index))
    refused = read_site(out)["refused"]
    for r in refused:
        for message in r["problems"]:
            print(f"refused {r['bundle']}: {message}", file=sys.stderr)
    raise typer.Exit(1 if refused else 0)
