"""``mrscore setups``: list, show, describe and export the reference setups; import new ones."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from mrscore.cli.app import app
from mrscore.errors import MrscoreError, problem

if TYPE_CHECKING:
    from rich.console import Console

    from mrscore.setups.registry import SetupDatabase
    from mrscore.spec.setup import Setup
    from mrscore.spec.sweep import Sweep

setups_app = typer.Typer(
    name="setups",
    help="The reference setup database: list, show, describe, export maps, import terrains.",
    no_args_is_help=True,
)
import_app = typer.Typer(
    name="import",
    help="Turn a public environment file into a setup (and its ground truth).",
    no_args_is_help=True,
)
app.add_typer(setups_app, name="setups")
setups_app.add_typer(import_app, name="import")


def default_registry() -> SetupDatabase:
    """The reference setup database (imported on use: registering the verbs stays cheap)."""
    from mrscore.setups.registry import default_registry as registry

    return registry()


def _one_setup(ref: str) -> Setup:
    """A single setup by id or file; a sweep is refused with the ids it holds."""
    resolved = default_registry().resolve(ref)
    if isinstance(resolved, list):
        first = resolved[0].id if resolved else ""
        msg = problem(
            None,
            "id",
            ref,
            f"is a sweep of {len(resolved)} setups",
            f"name one of its setups, e.g. {first}",
        )
        raise MrscoreError(msg)
    return resolved


def _console() -> Console:
    """Rich on a terminal; wide plain text when piped, so that tables do not wrap, unless
    ``COLUMNS`` gives the width to fit."""
    import os

    from rich.console import Console

    console = Console()
    if not console.is_terminal and not os.environ.get("COLUMNS", "").isdigit():
        console = Console(width=250)
    return console


def natural_key(text: str) -> tuple[tuple[int, int | str], ...]:
    """Sort key that orders the numbers inside ``text`` by value: ``n2`` before ``n10``."""
    return tuple(
        (0, int(part)) if part.isdigit() else (1, part) for part in re.split(r"(\d+)", text) if part
    )


def _plain(console: Console, text: str) -> None:
    console.print(text, markup=False, highlight=False, soft_wrap=True)


@setups_app.command("list")
def list_command(
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON list.")] = False,
    family: Annotated[
        str | None, typer.Option("--family", help="Only this family (namespace).")
    ] = None,
) -> None:
    """List the setups and sweeps of the reference database."""
    from rich import box
    from rich.table import Table

    entries = sorted(
        (e for e in default_registry().entries() if family is None or e.family == family),
        key=lambda e: natural_key(e.id),
    )
    if as_json:
        rows = [
            {
                "id": e.id,
                "kind": e.kind,
                "title": e.title,
                "family": e.family,
                "fleet_size": e.fleet_size,
                "terrain": e.terrain,
                "deprecated": e.deprecated,
                "superseded_by": e.superseded_by,
            }
            for e in entries
        ]
        typer.echo(json.dumps(rows, indent=2, ensure_ascii=False))
        return
    columns = {
        "id": [e.id for e in entries],
        "kind": [e.kind for e in entries],
        "title": [e.title for e in entries],
        "family": [e.family for e in entries],
        "robots": ["" if e.fleet_size is None else str(e.fleet_size) for e in entries],
        "terrain": [e.terrain for e in entries],
        "status": [
            f"deprecated: use {e.superseded_by}" if e.superseded_by else "" for e in entries
        ],
    }
    if all(e.id.split("/")[0] == e.family for e in entries):
        del columns["family"]  # it is the id's namespace, already on every row
    shown = {name: cells for name, cells in columns.items() if any(cells)}
    console = _console()
    table = Table(
        title=f"{len(entries)} reference entries",
        box=box.SIMPLE_HEAD if console.is_terminal else None,
    )
    for name in shown:
        # Ids stay whole (they are typed back); the title takes the width left and folds.
        table.add_column(
            name,
            no_wrap=name in ("id", "kind", "robots"),
            overflow="fold",
            ratio=1 if name == "title" else None,
            min_width=12 if name == "title" else None,
        )
    for row in zip(*shown.values(), strict=True):
        table.add_row(*row)
    console.print(table)


@setups_app.command("show")
def show_command(
    ref: Annotated[str, typer.Argument(help="A setup or sweep id, or a setup/sweep file.")],
) -> None:
    """Print a setup (every field, defaults filled in) or a sweep as YAML.

    A setup of the database is printed so that it is valid from any folder: its terrain is
    named by a database reference (mrscore:FAMILY/terrains/FILE), which every installation
    resolves; the printed setup has the reference's content hash (the first line). Start a
    variant with `mrscore setups copy`.
    """
    from rich.console import Console

    from mrscore.setups.registry import portable_setup
    from mrscore.spec.hashing import setup_hash
    from mrscore.spec.loader import dump_yaml, load_setup_or_sweep
    from mrscore.spec.setup import Setup

    registry = default_registry()
    model: Setup | Sweep
    from_database = False
    if ref in registry.sweep_ids():
        model = registry.sweep(ref)
    elif Path(ref).is_file():
        model = load_setup_or_sweep(ref)
    else:
        model = registry.get(ref)
        from_database = True
    console = Console()
    if isinstance(model, Setup):
        try:
            _plain(console, f"# setup_hash: {setup_hash(model)}")
        except MrscoreError as exc:
            _plain(console, f"# setup_hash: unavailable ({exc})")
        if from_database:
            model = portable_setup(model)
            _plain(
                console,
                "# valid from any folder, with the reference's hash; to edit a variant: "
                "mrscore setups copy ID DIR",
            )
    _plain(console, dump_yaml(model).rstrip("\n"))


@setups_app.command("copy")
def copy_command(
    ref: Annotated[str, typer.Argument(help="A setup id (or setup file) to start from.")],
    folder: Annotated[
        Path, typer.Argument(help="Folder to write the setup and its terrain into.", readable=False)
    ],
    setup_id: Annotated[
        str | None, typer.Option("--id", help="Id of the copy, ns/name-vN (default: the same).")
    ] = None,
) -> None:
    """Write an editable copy of a setup and its terrain files into a folder.

    The way to start a variant of a reference setup: edit the copy (give it a new --id),
    then validate, run or score with it. An unedited copy is the reference setup (same
    content hash); nothing that exists is overwritten.
    """
    from mrscore.setups.registry import copy_setup

    setup = _one_setup(ref)
    written = copy_setup(setup, folder, setup_id=setup_id)
    _plain(_console(), f"wrote {written}")


def _shown(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list | tuple):
        items = [_shown(v) for v in value]
        return "[" + ", ".join(items[:12]) + (", ..." if len(items) > 12 else "") + "]"
    if isinstance(value, dict):
        return ", ".join(f"{k}: {_shown(v)}" for k, v in value.items())
    return str(value)


@setups_app.command("describe")
def describe_command(
    ref: Annotated[str, typer.Argument(help="A setup id or setup file.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Terrain descriptors of the ground truth: areas, obstacle density, forks, corridor widths."""
    from rich import box
    from rich.table import Table

    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.descriptors import describe

    setup = _one_setup(ref)
    values = describe(setup, load_ground_truth(setup)).model_dump(mode="json")
    if as_json:
        typer.echo(json.dumps({"setup_id": setup.id, **values}, indent=2, ensure_ascii=False))
        return
    console = _console()
    table = Table(title=f"{setup.id}", box=box.SIMPLE_HEAD if console.is_terminal else None)
    table.add_column("descriptor")
    table.add_column("value", overflow="fold")
    for key, value in values.items():
        table.add_row(str(key), _shown(value))
    console.print(table)


@setups_app.command("export-map")
def export_map_command(
    ref: Annotated[str, typer.Argument(help="A setup id or setup file.")],
    out: Annotated[Path, typer.Option("--out", help="Folder to write into.", readable=False)],
    resolution: Annotated[
        float | None,
        typer.Option("--resolution", help="Cell size in metres (default: the scoring one)."),
    ] = None,
) -> None:
    """Write the ground truth as a map_server map (YAML + PGM)."""
    from mrscore._atomic import unwritable_reason
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.adapters.map_server import write_map

    reason = unwritable_reason(out)
    if reason is not None:
        raise MrscoreError(problem(out, "--out", None, reason, "give a folder you may write to"))
    setup = _one_setup(ref)
    resolution_m = resolution if resolution is not None else setup.protocol.scoring_resolution_m
    if not resolution_m > 0:
        msg = problem(None, "--resolution", resolution, "must be positive", "give metres per cell")
        raise MrscoreError(msg)
    grid = load_ground_truth(setup).grid(resolution_m)
    name = setup.id.replace("/", "_")
    written = write_map(grid, out / f"{name}.yaml")
    _plain(_console(), f"wrote {written}")


#: The options every importer takes: the id of the new setup and where to write it.
_NewSetupId = Annotated[str, typer.Option("--id", help="Id of the new setup, ns/name-vN.")]
_SetupOut = Annotated[Path, typer.Option("--out", help="Folder to write the setup into.")]


def _run_importer(name: str, source: Path, setup_id: str, out: Path) -> None:
    """Call the importer ``mrscore.setups.importers.<name>`` and print the file it wrote."""
    from mrscore.setups import importers

    importer = getattr(importers, name)
    written = importer(source, setup_id, out)
    _plain(_console(), f"wrote {written}")


@import_app.command("movingai")
def import_movingai_command(
    file: Annotated[Path, typer.Argument(help="A MovingAI .map grid.")],
    setup_id: _NewSetupId,
    out: _SetupOut,
) -> None:
    """Import a MovingAI benchmark grid as a setup."""
    _run_importer("import_movingai", file, setup_id, out)


@import_app.command("map-server")
def import_map_server_command(
    yaml_file: Annotated[Path, typer.Argument(help="A map_server map YAML.")],
    setup_id: _NewSetupId,
    out: _SetupOut,
) -> None:
    """Import a map_server map (YAML + image) as a setup."""
    _run_importer("import_map_server", yaml_file, setup_id, out)


@import_app.command("houseexpo")
def import_houseexpo_command(
    json_file: Annotated[Path, typer.Argument(help="A HouseExpo house outline (JSON).")],
    setup_id: _NewSetupId,
    out: _SetupOut,
) -> None:
    """Import a HouseExpo-style house outline as a setup with exact geometry."""
    _run_importer("import_houseexpo", json_file, setup_id, out)
