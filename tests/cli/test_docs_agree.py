"""The pages and the command line agree: every ``mrscore`` command a page shows names verbs
and options the CLI has, and the example output folders are the ones ``mrscore run`` makes."""

from __future__ import annotations

import re
import shlex
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer

from mrscore.cli import _load_verbs
from mrscore.cli.app import app
from mrscore.runner.reference import safe_name
from mrscore.setups.registry import default_registry

ROOT = Path(__file__).parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]

_load_verbs()


def documented_commands(text: str) -> Iterator[str]:
    """The ``mrscore ...`` command lines of a page: in code blocks (continuation lines
    joined, prompts and comments dropped) and in inline code."""
    for block in re.findall(r"```[\w-]*\n(.*?)```", text, re.S):
        for line in re.sub(r"\\\n\s*", " ", block).splitlines():
            line = line.strip().removeprefix("$").strip()
            if line.startswith("mrscore "):
                yield line.split(" #", 1)[0]
    yield from re.findall(r"`(mrscore [^`]+)`", text)


def unknown_words(command: str, root: Any) -> list[str]:
    """The verbs and options of ``command`` that the CLI ``root`` does not have."""
    try:
        words = shlex.split(command)
    except ValueError:  # prose in inline code, not a command line
        return []
    node, i = root, 1
    while i < len(words) and hasattr(node, "commands") and words[i] in node.commands:
        node, i = node.commands[words[i]], i + 1
    if hasattr(node, "commands"):
        rest = [w for w in words[i:] if not w.startswith("-")]
        return [f"verb {rest[0]!r}"] if rest and not rest[0].startswith("<") else []
    names = {o for p in node.params for o in (*p.opts, *p.secondary_opts)} | {"--help"}
    return [
        f"option {w.split('=')[0]}"
        for w in words[i:]
        if w.startswith("--") and w.split("=")[0] not in names
    ]


def test_every_documented_command_uses_verbs_and_options_the_cli_has() -> None:
    root = typer.main.get_command(app)
    found = [
        (page.relative_to(ROOT).as_posix(), command)
        for page in PAGES
        for command in documented_commands(page.read_text())
    ]
    assert len(found) > 50  # the pages show commands, and the check reads them
    wrong = [
        f"{page}: {command}: {word}"
        for page, command in found
        for word in unknown_words(command, root)
    ]
    assert wrong == []


def test_the_check_catches_a_wrong_option_and_verb() -> None:
    root = typer.main.get_command(app)
    page = "```\nmrscore score --setup s.yaml \\\n  --kitti_rate 10 --trajectory a.kitti\n```\n"
    (command,) = documented_commands(page)
    assert unknown_words(command, root) == ["option --kitti_rate"]
    assert unknown_words("mrscore score --kitti-rate 10", root) == []
    assert unknown_words("mrscore setups lst", root) == ["verb 'lst'"]


def test_example_output_folders_are_the_ones_mrscore_run_makes() -> None:
    registry = default_registry()
    ids = [e.id for e in registry.entries()]
    names = {safe_name(i) for i in ids}
    examples = {
        (page.relative_to(ROOT).as_posix(), folder)
        for page in PAGES
        for folder in re.findall(r"mrscore-out/([\w.-]+)", page.read_text())
    }
    assert examples
    # A split sweep writes each part beside it: mrscore-out/<sweep>__<axis>-<values>.
    wrong = [
        (page, folder)
        for page, folder in examples
        if not any(folder == n or folder.startswith(f"{n}__") for n in names)
    ]
    assert wrong == []
    assert "--baselines" in {
        o for p in root_command("leaderboard", "build").params for o in p.opts
    }


def root_command(*path: str) -> Any:
    node: Any = typer.main.get_command(app)
    for name in path:
        node = node.commands[name]
    return node


def test_the_citation_file_names_this_version_and_the_paper() -> None:
    import tomllib

    import yaml

    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert citation["cff-version"] == "1.2.0"
    assert {"message", "title", "authors", "version", "license"} <= set(citation)
    assert str(citation["version"]) == project["version"]
    assert citation["license"] == project["license"]["text"]
    (paper,) = citation["references"]
    assert paper["title"] == "Metrics for Performance Benchmarking of Multi-robot Exploration"
    names = [a["family-names"] for a in paper["authors"]]
    assert names == ["Yan", "Fabresse", "Laval", "Bouraqadi"]
    assert paper["year"] == 2015 and "IROS" in paper["conference"]["name"]
