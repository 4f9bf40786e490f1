"""``mrscore validate`` and ``mrscore spec schemas``: output lines, exit codes, --json, --strict."""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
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


def test_a_bad_navigation_value_exits_1_with_one_line_naming_it(world: Path) -> None:
    doc = yaml.safe_load((world / "room.setup.yaml").read_text())
    doc["robot_types"][0]["navigation"] = {"progress_timeout_s": -3.0, "blacklist_s": 30.0}
    bad = world / "bad_navigation.yaml"
    bad.write_text(yaml.safe_dump(doc))
    result = runner.invoke(app, ["validate", str(bad)])
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"error: {bad}: robot_types.0.navigation.progress_timeout_s = -3.0: input should be "
        "greater than 0; give a value above 0 seconds",
        "1 file, 1 error, 0 warnings",
    ]


def test_a_bad_scan_matching_value_exits_1_with_one_line_naming_it(world: Path) -> None:
    doc = yaml.safe_load((world / "room.setup.yaml").read_text())
    doc["robot_types"][0]["localization"] = "scan_matching"
    doc["robot_types"][0]["scan_matching"] = {"correction_time_s": 0.0}
    bad = world / "bad_scan_matching.yaml"
    bad.write_text(yaml.safe_dump(doc))
    result = runner.invoke(app, ["validate", str(bad)])
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"error: {bad}: robot_types.0.scan_matching.correction_time_s = 0.0: input should be "
        "greater than 0; give a value above 0 seconds",
        "1 file, 1 error, 0 warnings",
    ]


def test_a_scan_matching_block_without_its_mode_exits_1_with_one_line(world: Path) -> None:
    doc = yaml.safe_load((world / "room.setup.yaml").read_text())
    doc["robot_types"][0]["scan_matching"] = {"correction_time_s": 2.0}
    bad = world / "unused_scan_matching.yaml"
    bad.write_text(yaml.safe_dump(doc))
    result = runner.invoke(app, ["validate", str(bad)])
    assert result.exit_code == 1
    assert result.output.splitlines() == [
        f"error: {bad}: robot_types.0.scan_matching: used only with localization: "
        "scan_matching, and localization is 'perfect'; set localization: scan_matching, or "
        "leave scan_matching out",
        "1 file, 1 error, 0 warnings",
    ]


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


# --------------------------------------------------------------------------- bad input, one line


def _cli(
    argv: list[str], monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> tuple[int, list[str], list[str]]:
    """Run the console script in-process: (exit code, stdout lines, stderr lines)."""
    monkeypatch.setattr(sys, "argv", ["mrscore", *argv])
    with pytest.raises(SystemExit) as info:
        main()
    code = info.value.code
    out = capsys.readouterr()
    return (code if isinstance(code, int) else 1), out.out.splitlines(), out.err.splitlines()


def _validate(*paths: Path) -> tuple[int, list[str]]:
    result = runner.invoke(app, ["validate", *map(str, paths)])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    assert "Traceback" not in result.output
    return result.exit_code, result.output.splitlines()


def _room_text() -> str:
    return (CORPUS / "room.setup.yaml").read_text()


def _write(world: Path, name: str, text: str) -> Path:
    path = world / name
    path.write_text(text)
    return path


def test_duplicate_keys_are_refused_with_both_lines(world: Path) -> None:
    text = _room_text().replace(
        "protocol: {target_explored_fraction: 0.99, timeout_s: 600, runs: 2, "
        "scoring_resolution_m: 0.1}",
        "protocol:\n  timeout_s: 2000\n  runs: 2\n  timeout_s: 5\n",
    )
    dup = _write(world, "dup.yaml", text)
    line = text.splitlines().index("  timeout_s: 2000") + 1
    code, out = _validate(dup)
    assert code == 1
    assert out == [
        f"error: {dup}: protocol.timeout_s: duplicate key: given on lines {line} and "
        f"{line + 2}; only one value can count; keep one of them",
        "1 file, 1 error, 0 warnings",
    ]
    flow = _write(world, "flow.yaml", _room_text().replace("count: 2}", "count: 2, count: 3}"))
    code, out = _validate(flow)
    assert code == 1 and out[0].startswith(
        f"error: {flow}: fleet.groups.0.count: duplicate key: given twice on line 13;"
    ), out
    data = json.loads(json.dumps(yaml.safe_load(_room_text())))
    as_json = json.dumps(data).replace('"runs": 2', '"runs": 2, "runs": 3')
    dup_json = _write(world, "dup.json", as_json)
    code, out = _validate(dup_json)
    assert code == 1
    assert out[0] == (
        f"error: {dup_json}: protocol.runs: duplicate key: given more than once; only one "
        "value can count; keep one of them"
    )


def test_merge_keys_may_override_what_they_merge(world: Path) -> None:
    text = _room_text().replace(
        "protocol: {target_explored_fraction: 0.99, timeout_s: 600, runs: 2, "
        "scoring_resolution_m: 0.1}",
        "protocol:\n  <<: {timeout_s: 900, runs: 3}\n  timeout_s: 600\n",
    )
    code, out = _validate(_write(world, "merged.yaml", text))
    assert (code, out) == (0, ["1 file, 0 errors, 0 warnings"])


@pytest.mark.parametrize(
    ("old", "new", "field", "message"),
    [
        (
            "count: 2",
            "count: true",
            "fleet.groups.0.count = True",
            "must be an integer, not the boolean true; write an integer",
        ),
        (
            "count: 2",
            'count: "3"',
            "fleet.groups.0.count = '3'",
            "must be an integer, not a string; write an integer without quotes",
        ),
        (
            "count: 2",
            "count: 2.0",
            "fleet.groups.0.count = 2.0",
            "must be an integer, not a number with a fraction or exponent",
        ),
        (
            "timeout_s: 600",
            'timeout_s: "600"',
            "protocol.timeout_s = '600'",
            "must be a number, not a string; write a number of seconds without quotes",
        ),
        (
            "timeout_s: 600",
            "timeout_s: yes",
            "protocol.timeout_s = True",
            "must be a number, not the boolean true",
        ),
        (
            "scoring_resolution_m: 0.1",
            'scoring_resolution_m: "1e-1"',
            "protocol.scoring_resolution_m = '1e-1'",
            "must be a number, not a string",
        ),
        (
            "timeout_s: 600",
            "timeout_s: 0600",
            "protocol.timeout_s = '0600'",
            "a leading zero makes it an octal number in YAML 1.1, read as 384; write the number "
            "without leading zeros or colons, or quote it for text",
        ),
        (
            "timeout_s: 600",
            "timeout_s: 10:00",
            "protocol.timeout_s = '10:00'",
            "a colon makes it a base-60 number in YAML 1.1, read as 600",
        ),
    ],
)
def test_numbers_are_typed(world: Path, old: str, new: str, field: str, message: str) -> None:
    bad = _write(world, "typed.yaml", _room_text().replace(old, new))
    code, out = _validate(bad)
    assert code == 1
    assert len(out) == 2 and out[0].startswith(f"error: {bad}: {field}: {message}"), out


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("scoring_resolution_m: 0.1", "scoring_resolution_m: 1e-1"),
        ("scoring_resolution_m: 0.1", "scoring_resolution_m: 1.0e-1"),
        ("scoring_resolution_m: 0.1", "scoring_resolution_m: 10E-2"),
        ("timeout_s: 600", "timeout_s: 6e2"),
        ("timeout_s: 600", "timeout_s: 600.0"),
        ("max_range_m: 30", "max_range_m: +3.0e+1"),
    ],
)
def test_numbers_in_every_plain_yaml_spelling_are_accepted(world: Path, old: str, new: str) -> None:
    good = _write(world, "spelled.yaml", _room_text().replace(old, new))
    assert _validate(good) == (0, ["1 file, 0 errors, 0 warnings"])


def test_a_huge_integer_is_one_line_not_an_internal_error(world: Path) -> None:
    digits = "9" * 100_000
    huge = _write(world, "huge.yaml", _room_text().replace("count: 2", f"count: {digits}"))
    code, out = _validate(huge)
    assert code == 1
    assert out == [
        f"error: {huge}: fleet.groups.0.count: an integer of 100000 digits (line 13) is too "
        "large; mrscore reads integers of at most 100 digits; give a value in the field's range",
        "1 file, 1 error, 0 warnings",
    ]
    data = yaml.safe_load(_room_text())
    text = json.dumps(data).replace('"runs": 2', f'"runs": -{digits}')
    code, out = _validate(_write(world, "huge.json", text))
    assert code == 1 and "protocol.runs: an integer of 100000 digits is too large" in out[0]


def _oversized(world: Path) -> Path:
    return _write(
        world,
        "fine.yaml",
        _room_text().replace("scoring_resolution_m: 0.1", "scoring_resolution_m: 1e-9"),
    )


def test_an_oversized_scoring_grid_is_refused_by_validate(world: Path) -> None:
    fine = _oversized(world)
    code, out = _validate(fine)
    assert code == 1
    # 10 m / 1e-9 m = 1e10 cells a side; 1e8 cells fit a 10 m square at 0.001 m.
    assert out == [
        f"error: {fine}: protocol.scoring_resolution_m = 1e-09: the scoring grid of the 10 m x "
        "10 m extent at 1e-09 m per cell is 1e+10 x 1e+10 = 1e+20 cells, more than the limit "
        "of 100,000,000 cells; set scoring_resolution_m to at least 0.001 m, or make the "
        "extent smaller",
        "1 file, 1 error, 0 warnings",
    ]
    wide = _write(
        world,
        "wide.yaml",
        _room_text().replace("x_max_m: 5, y_max_m: 5", "x_max_m: 2000000, y_max_m: 2000000"),
    )
    code, out = _validate(wide)
    assert code == 1 and len(out) == 2
    assert "2e+07 x 2e+07 = 4e+14 cells, more than the limit" in out[0], out
    # The bound itself: a 10 m square at 0.001 m is exactly 1e8 cells, accepted.
    edge = _write(
        world,
        "edge.yaml",
        _room_text().replace("scoring_resolution_m: 0.1", "scoring_resolution_m: 0.001"),
    )
    code, out = _validate(edge)
    assert not any("limit of" in line for line in out), out


@pytest.mark.parametrize("verb", ["describe", "run", "score"])
def test_an_oversized_scoring_grid_is_refused_by_every_command(
    world: Path, verb: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    fine = _oversized(world)
    out_dir = world / "out"
    argv = {
        "describe": ["setups", "describe", str(fine)],
        "run": ["run", str(fine), "--out", str(out_dir)],
        "score": ["score", "--setup", str(fine), "--runlog", str(world)],
    }[verb]
    code, out, err = _cli(argv, monkeypatch, capsys)
    assert code == 1
    assert out == []
    assert err == [
        f"mrscore: error: {fine}: protocol.scoring_resolution_m = 1e-09: the scoring grid of "
        "the 10 m x 10 m extent at 1e-09 m per cell is 1e+10 x 1e+10 = 1e+20 cells, more than "
        "the limit of 100,000,000 cells; set scoring_resolution_m to at least 0.001 m, or make "
        "the extent smaller"
    ]
    assert not out_dir.exists()


def test_an_empty_folder_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "empty" / "sub").mkdir(parents=True)
    (tmp_path / "empty" / "notes.txt").write_text("nothing to check\n")
    code, out = _validate(tmp_path / "empty")
    assert code == 1
    assert out == [
        f"error: {tmp_path / 'empty'}: holds nothing to check: no .yaml, .yml or .json file, "
        "RunLog folder or bundle in it or below it; give the folder of your setups, sweeps, "
        "geometry, adapter profiles, RunLogs or bundles",
        "0 files, 1 error, 0 warnings",
    ]


@pytest.mark.parametrize("axis", ["explorers", "mergers"])
def test_an_empty_algorithm_list_is_an_error(world: Path, axis: str) -> None:
    doc = yaml.safe_load((CORPUS / "room.sweep.yaml").read_text())
    doc["algorithms"][axis] = []
    sweep = _write(world, "empty.sweep.yaml", yaml.safe_dump(doc))
    code, out = _validate(sweep)
    assert code == 1
    assert out == [
        f"error: {sweep}: algorithms.{axis} = []: is empty, so the run would fall back to the "
        f"default {axis}; name at least one, or leave {axis} out for the defaults",
        "1 file, 1 error, 0 warnings",
    ]
    doc["algorithms"][axis] = ["greedy", "greedy"]
    code, out = _validate(_write(world, "twice.sweep.yaml", yaml.safe_dump(doc)))
    assert code == 1 and "names ['greedy'] more than once; list each once" in out[0], out


@pytest.mark.parametrize(
    ("axis", "message"),
    [
        ({"name": "n", "path": "fleet.groups.0.count", "values": []}, "axis 'n' has no values"),
        ({"name": "t", "values": {}}, "axis 't' has no values"),
    ],
)
def test_an_empty_sweep_axis_is_an_error(
    world: Path, axis: dict[str, object], message: str
) -> None:
    doc = yaml.safe_load((CORPUS / "room.sweep.yaml").read_text())
    doc["axes"][1] = axis
    doc["id_template"] = "test/{terrain}-" + "{" + str(axis["name"]) + "}-v1"
    code, out = _validate(_write(world, "axis.sweep.yaml", yaml.safe_dump(doc)))
    assert code == 1 and len(out) == 2 and message in out[0], out
    doc["axes"] = []
    code, out = _validate(_write(world, "axes.sweep.yaml", yaml.safe_dump(doc)))
    assert code == 1 and "axes" in out[0], out


def test_a_bundle_archive_is_checked_as_a_bundle(tmp_path: Path) -> None:
    import zipfile

    bundle = tmp_path / "my-bundle.zip"
    with zipfile.ZipFile(bundle, "w") as zf:
        zf.writestr("manifest.json", json.dumps({"kind": "bundle", "spec_version": 1}))
    code, out = _validate(bundle)
    assert code == 1
    assert out == [
        f"error: {bundle}: manifest.json: metadata: field required; add metadata",
        f"error: {bundle}: manifest.json: entries: field required; add entries",
        "1 file, 2 errors, 0 warnings",
    ]
    garbage = tmp_path / "garbage.tar.gz"
    garbage.write_bytes(b"\x00\xff not an archive")
    code, out = _validate(garbage)
    assert code == 1 and len(out) == 2 and "UTF-8" not in out[0], out
    assert out[0].startswith(f"error: {garbage}: "), out
    # In a folder, archives are bundles too.
    code, out = _validate(tmp_path)
    assert code == 1 and out[-1] == "2 files, 3 errors, 0 warnings", out


def test_a_folder_of_map_yamls_lints_them(tmp_path: Path) -> None:
    maps = tmp_path / "maps"
    maps.mkdir()
    (maps / "lab.yaml").write_text(
        "image: lab.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    code, out = _validate(maps)
    assert code == 1
    assert len(out) == 2 and out[0].startswith(f"error: {maps / 'lab.yaml'}: image = 'lab.pgm'")
    assert out[1] == "1 file, 1 error, 0 warnings"
    (maps / "lab.pgm").write_bytes(b"P5\n4 4\n255\n" + bytes([254] * 16))
    assert _validate(maps) == (0, ["1 file, 0 errors, 0 warnings"])


# --------------------------------------------------------------------------- unreadable paths

NOBODY = 65534


def _validate_as_nobody(*paths: Path) -> tuple[int, list[str]]:
    """``mrscore validate`` in a forked child that has dropped root to an unprivileged uid,
    so that mode bits apply even when the tests run as root."""
    _validate(*paths)  # import everything the command needs while files can be read
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        try:
            os.close(read)
            os.setgroups([])
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            result = runner.invoke(app, ["validate", *map(str, paths)])
            crashed = not (result.exception is None or isinstance(result.exception, SystemExit))
            payload = {"code": result.exit_code, "out": result.output, "crashed": crashed}
        except BaseException as exc:
            payload = {"code": -1, "out": repr(exc), "crashed": True}
        os.write(write, json.dumps(payload).encode())
        os._exit(0)
    os.close(write)
    chunks = []
    while chunk := os.read(read, 65536):
        chunks.append(chunk)
    os.close(read)
    os.waitpid(pid, 0)
    payload = json.loads(b"".join(chunks))
    assert not payload["crashed"], payload["out"]
    return payload["code"], payload["out"].splitlines()


@pytest.fixture
def private() -> Iterator[Path]:
    """A world-traversable folder (the unprivileged child must reach into it)."""
    if os.geteuid() == 0:
        if not hasattr(os, "fork"):
            pytest.skip("dropping root needs os.fork")
        probe = os.fork()
        if probe == 0:  # pragma: no cover - the child
            try:
                os.setgid(NOBODY)
                os.setuid(NOBODY)
            except OSError:
                os._exit(1)
            os._exit(0)
        _, status = os.waitpid(probe, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            pytest.skip("running as root without the right to switch to an unprivileged uid")
    folder = Path(tempfile.mkdtemp(prefix="mrscore-perm-"))
    folder.chmod(0o755)
    yield folder
    for p in [folder, *folder.rglob("*")]:
        p.chmod(0o755)
    shutil.rmtree(folder)


def _run_validate(*paths: Path) -> tuple[int, list[str]]:
    return _validate_as_nobody(*paths) if os.geteuid() == 0 else _validate(*paths)


def test_an_unreadable_file_is_one_line(private: Path) -> None:
    setup = private / "room.setup.yaml"
    setup.write_text(_room_text())
    setup.chmod(0o600 if os.geteuid() == 0 else 0)
    code, out = _run_validate(setup)
    assert code == 1
    assert out == [
        f"error: {setup}: cannot read the file (Permission denied); check its permissions",
        "1 file, 1 error, 0 warnings",
    ]


def test_an_unreadable_folder_is_one_line(private: Path) -> None:
    folder = private / "setups"
    folder.mkdir()
    (folder / "room.setup.yaml").write_text(_room_text())
    folder.chmod(0)
    code, out = _run_validate(folder)
    assert code == 1
    assert out == [
        f"error: {folder}: cannot read the folder (Permission denied); check its permissions",
        "1 file, 1 error, 0 warnings",
    ]
    # Inside a folder that is searched, and as a path through it.
    code, out = _run_validate(private)
    assert code == 1 and out[0].startswith(f"error: {folder}: cannot read the folder"), out
    code, out = _run_validate(folder / "room.setup.yaml")
    assert code == 1
    assert out[0] == (
        f"error: {folder / 'room.setup.yaml'}: cannot read the path (Permission denied); check "
        "its permissions"
    )
    # A folder that can be listed but not entered: its entries cannot be read.
    folder.chmod(0o444)
    code, out = _run_validate(folder)
    assert code == 1
    assert out == [
        f"error: {folder / 'room.setup.yaml'}: cannot read the file (Permission denied); check "
        "its permissions",
        "1 file, 1 error, 0 warnings",
    ]


def test_deeply_nested_yaml_is_one_line_not_a_crashed_process(world: Path) -> None:
    # libyaml's composer recurses in C; run in a child so that a regression fails this test
    # instead of killing the test session.
    import subprocess

    deep = _write(world, "deep.yaml", "[" * 100_000 + "]" * 100_000 + "\n")
    geometry = world / "terrains" / "deep.geometry.yaml"
    geometry.write_text("kind: geometry\nspec_version: 1\nextent: " + "[" * 50_000 + "\n")
    setup = _write(
        world,
        "deep.setup.yaml",
        _room_text().replace("terrains/room.geometry.yaml", "terrains/deep.geometry.yaml"),
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    result = subprocess.run(
        [sys.executable, "-m", "mrscore", "validate", str(deep), str(setup)],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert result.returncode == 1, result.stderr
    assert result.stdout.splitlines() == [
        f"error: {deep}: line 1: the document nests collections more than 200 deep; flatten it",
        f"error: {setup}: {geometry}: cannot be parsed (line 3: the document nests collections "
        "more than 200 deep); flatten it",
        "2 files, 2 errors, 0 warnings",
    ]


def test_an_unchecked_laser_is_an_info_line_that_strict_passes(world: Path) -> None:
    doc = yaml.safe_load((world / "room.setup.yaml").read_text())
    doc["robot_types"][0]["laser"]["model_name"] = "Velodyne VLP-16"
    path = world / "velodyne.yaml"
    path.write_text(yaml.safe_dump(doc))
    result = runner.invoke(app, ["validate", "--strict", str(path)])
    assert result.exit_code == 0, result.output
    first, last = result.output.splitlines()
    assert first.startswith(f"info: {path}: robot_types.0.laser.max_range_m = 30.0: not checked")
    assert last == "1 file, 0 errors, 0 warnings"
