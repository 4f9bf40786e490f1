"""Atomic writing: the target holds the old content or the new, and no temporary is left."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrscore._atomic import atomic_file, atomic_write_bytes, atomic_write_text, replace_directory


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
