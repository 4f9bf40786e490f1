"""Atomic writing: the target holds the old content or the new, and no temporary is left."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from mrscore._atomic import (
    atomic_file,
    atomic_write_bytes,
    atomic_write_text,
    replace_directory,
    temporary_dir,
    temporary_file,
)


def test_text_is_written_into_new_folders_and_replaces(tmp_path: Path) -> None:
    target = tmp_path / "a" / "b" / "page.html"
    atomic_write_text(target, "first\r\n")
    atomic_write_text(target, "second ü\n")
    assert target.read_bytes() == "second ü\n".encode()
    assert sorted(p.name for p in target.parent.iterdir()) == ["page.html"]


def test_a_failed_write_keeps_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "results.parquet"
    atomic_write_bytes(target, b"old")
    with pytest.raises(RuntimeError, match="disk full"), atomic_file(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("disk full")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["results.parquet"]


def test_replace_directory_swaps_whole_folders(tmp_path: Path) -> None:
    final = tmp_path / "run"
    for content, aside in (("one", None), ("two", None), ("three", tmp_path / ".trash-x")):
        staged = tmp_path / f".staging-{content}"
        staged.mkdir()
        (staged / "file.txt").write_text(content)
        replace_directory(staged, final, aside=aside)
        assert (final / "file.txt").read_text() == content
        assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.fixture(params=[0o022, 0o077], ids=["umask022", "umask077"])
def umask(request: pytest.FixtureRequest) -> Iterator[int]:
    old = os.umask(request.param)
    try:
        yield int(request.param)
    finally:
        os.umask(old)


def test_files_get_the_mode_of_any_new_file(tmp_path: Path, umask: int) -> None:
    plain = tmp_path / "plain.txt"
    plain.write_text("x")  # what every other tool makes
    target = tmp_path / "report.html"
    atomic_write_text(target, "<html></html>")
    with atomic_file(tmp_path / "results.parquet") as tmp:
        tmp.write_bytes(b"PAR1")
    expected = 0o666 & ~umask
    assert stat.S_IMODE(plain.stat().st_mode) == expected
    assert stat.S_IMODE(target.stat().st_mode) == expected
    assert stat.S_IMODE((tmp_path / "results.parquet").stat().st_mode) == expected


def test_a_replaced_file_takes_the_new_mode(tmp_path: Path, umask: int) -> None:
    target = tmp_path / "scorecard.json"
    target.write_text("{}")
    target.chmod(0o600)
    atomic_write_text(target, '{"a": 1}')
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask


def test_temporary_folders_get_the_mode_of_any_new_folder(tmp_path: Path, umask: int) -> None:
    made = temporary_dir(tmp_path, prefix=".run.")
    assert made.name.startswith(".run.") and made.name.endswith(".tmp")
    assert stat.S_IMODE(made.stat().st_mode) == 0o777 & ~umask
    final = tmp_path / "run"
    replace_directory(made, final)
    assert stat.S_IMODE(final.stat().st_mode) == 0o777 & ~umask


def test_temporary_names_do_not_clash(tmp_path: Path) -> None:
    names = {temporary_file(tmp_path, prefix=".x.").name for _ in range(50)}
    assert len(names) == 50
    assert len(list(tmp_path.iterdir())) == 50
