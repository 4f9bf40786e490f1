"""``mrscore validate`` and ``mrscore spec schemas``: output lines, exit codes, --json, --strict."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import mrscore.cli.validate  # noqa: F401  (registers the verbs)
from mrscore.cli import main
from mrscore.cli.app import app

CORPUS = Path(__file__).parents[1] / "spec" / "corpus" / "v1"
runner = CliRunner()


@pytest.fixture
def world(tmp_path: Path) -> Path:
    shutil.copytree(CORPUS, tmp_path / "w")
    return tmp_path / "w"


def _with(world: Path, name: str, **protocol: object) -> Path:
    doc = yaml.safe_load((world / "room.setup.yaml").read_text())
    doc["protocol"].update(protocol)
    path = world / name
    path.write_text(yaml.safe_dump(doc))
    return path


def test_valid_files_exit_0_with_a_summary(world: Path) -> None:
    result = runner.invoke(app, ["validate", str(world)])
    assert result.exit_code == 0, result.output
    assert result.output == "4 files, 0 errors, 0 warnings\n"


def test_errors_exit_1_one_line_each_and_plain_when_piped(world: Path) -> None:
    bad = _with(world, "bad.yaml", runs=0)
    result = runner.invoke(app, ["validate", str(bad), str(world / "room.setup.yaml")])
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"error: {bad}: protocol.runs = 0: input should be greater than or equal to 1; give a "
        "value of at least 1",
        "2 files, 1 error, 0 warnings",
    ]
    assert "\x1b[" not in result.output


def test_warnings_pass_unless_strict(world: Path) -> None:
    slow = _with(world, "slow.yaml", timeout_s=5)
    result = runner.invoke(app, ["validate", str(slow)])
    assert result.exit_code == 0
    assert result.output.splitlines()[0].startswith(f"warning: {slow}: protocol.timeout_s = 5.0: ")
    assert result.output.splitlines()[-1] == "1 file, 0 errors, 1 warning"
    strict = runner.invoke(app, ["validate", "--strict", str(slow)])
    assert strict.exit_code == 1
    assert strict.output.splitlines()[-1] == "1 file, 1 error, 0 warnings"


def test_json_lists_the_problems(world: Path) -> None:
    bad = _with(world, "bad.yaml", runs=0, timeout_s=5)
    result = runner.invoke(app, ["validate", "--json", str(bad)])
    assert result.exit_code == 1
    items = json.loads(result.output)
    assert [(i["severity"], i["field"], i["value"]) for i in items] == [
        ("error", "protocol.runs", 0)
    ]
    assert set(items[0]) == {"file", "field", "value", "severity", "message", "fix"}
    ok = runner.invoke(app, ["validate", "--json", str(world / "room.setup.yaml")])
    assert ok.exit_code == 0 and json.loads(ok.output) == []


def test_missing_path_is_a_problem_not_a_traceback(tmp_path: Path) -> None:
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 1
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert "nope.yaml: no such file or directory; check the path" in result.output


def test_spec_schemas_write_and_check(tmp_path: Path) -> None:
    check = runner.invoke(app, ["spec", "schemas", "--check", "--out", str(tmp_path)])
    assert check.exit_code == 1
    assert (
        f"setup: missing {tmp_path / 'setup.schema.json'}; run: mrscore spec schemas"
        in check.output
    )
    write = runner.invoke(app, ["spec", "schemas", "--out", str(tmp_path)])
    assert write.exit_code == 0
    assert (tmp_path / "sweep.schema.json").is_file()
    again = runner.invoke(app, ["spec", "schemas", "--check", "--out", str(tmp_path)])
    assert again.exit_code == 0, again.output
    assert "setup: up to date" in again.output


def test_committed_schemas_are_up_to_date() -> None:
    result = runner.invoke(app, ["spec", "schemas", "--check"])
    assert result.exit_code == 0, result.output


def test_console_script_prints_library_errors_as_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(sys, "argv", ["mrscore", "setups", "show", "zzz/none-v1"])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code == 1
    err = capsys.readouterr().err
    assert err == (
        "mrscore: error: id = 'zzz/none-v1': is not in the reference database; list the ids "
        "with: mrscore setups list\n"
    )
