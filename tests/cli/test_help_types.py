"""Every option's help names the kind of value it takes; a flag shows none."""

from __future__ import annotations

import re

import pytest
import typer
from typer.testing import CliRunner

from mrscore.cli import _load_verbs
from mrscore.cli.app import app

runner = CliRunner()
_load_verbs()


def _commands(group: typer.Typer, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    found = []
    for info in group.registered_commands:
        assert info.name is not None or info.callback is not None
        name = info.name or info.callback.__name__.replace("_", "-")  # type: ignore[union-attr]
        found.append((*prefix, name))
    for sub in group.registered_groups:
        assert sub.name is not None and sub.typer_instance is not None
        found.extend(_commands(sub.typer_instance, (*prefix, sub.name)))
    return found


def _help(*verb: str) -> str:
    result = runner.invoke(app, [*verb, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    return result.output


def _option_row(text: str, option: str) -> list[str]:
    (row,) = [line for line in text.splitlines() if re.search(rf"│\s*\*?\s*{option}\s", line)]
    return row.strip("│ ").split()


def test_every_command_is_found() -> None:
    commands = _commands(app)
    assert ("run",) in commands
    assert ("setups", "list") in commands
    assert ("setups", "import", "movingai") in commands


@pytest.mark.parametrize("verb", _commands(app), ids=" ".join)
def test_no_help_labels_a_value_by_its_python_type(verb: tuple[str, ...]) -> None:
    text = _help(*verb)
    assert re.search(r"<(bool|int|float|str|path|list\[\w+\])>", text) is None, text


def test_flags_show_no_value_numbers_and_paths_their_kind() -> None:
    listing = _help("setups", "list")
    assert _option_row(listing, "--json")[:2] == ["--json", "Print"]
    assert _option_row(listing, "--family")[:2] == ["--family", "TEXT"]
    export = _help("setups", "export-map")
    assert _option_row(export, "--resolution")[:2] == ["--resolution", "FLOAT"]
    assert _option_row(export, "--out")[:3] == ["*", "--out", "PATH"]
    run = _help("run")
    assert _option_row(run, "--runs")[:2] == ["--runs", "INTEGER"]
    assert _option_row(run, "--resume")[:2] == ["--resume", "Continue"]
    assert _option_row(run, "--where")[:2] == ["--where", "AXIS=VALUES"]  # its own metavar
