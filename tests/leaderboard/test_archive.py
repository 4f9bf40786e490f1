"""Untrusted bundles: no path escapes, no links, bounded sizes, archive bombs refused."""

from __future__ import annotations

import io
import os
import stat
import tarfile
import zipfile
from pathlib import Path

import pytest

from mrscore.errors import BundleError
from mrscore.leaderboard.archive import (
    BundleLimits,
    UnsafeBundleError,
    open_bundle,
    safe_member_path,
    scan_folder,
)


def _open(path: Path, limits: BundleLimits | None = None) -> None:
    with open_bundle(path, limits or BundleLimits()):
        pass


def _zip(path: Path, members: dict[str, bytes], *, symlinks: dict[str, str] | None = None) -> Path:
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
        for name, target in (symlinks or {}).items():
            info = zipfile.ZipInfo(name)
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            zf.writestr(info, target)
    return path


def _tar(path: Path, add: list[tarfile.TarInfo], data: dict[str, bytes]) -> Path:
    with tarfile.open(path, "w:gz") as tf:
        for ti in add:
            payload = data.get(ti.name)
            tf.addfile(ti, io.BytesIO(payload) if payload is not None else None)
    return path


def _file_info(name: str, data: bytes) -> tarfile.TarInfo:
    ti = tarfile.TarInfo(name)
    ti.size = len(data)
    return ti


def test_good_zip_is_extracted_into_a_fresh_folder(tmp_path: Path) -> None:
    z = _zip(tmp_path / "b.zip", {"manifest.json": b"{}", "runs/r1/runlog.json": b"{}"})
    with open_bundle(z) as root:
        assert (root / "runs/r1/runlog.json").read_bytes() == b"{}"
        assert not root.is_relative_to(tmp_path)
        kept = root
    assert not kept.exists()


def test_single_top_folder_is_the_root(tmp_path: Path) -> None:
    z = _zip(tmp_path / "b.zip", {"sub/manifest.json": b"{}", "sub/x.txt": b"x"})
    with open_bundle(z) as root:
        assert (root / "manifest.json").is_file()


@pytest.mark.parametrize("name", ["../evil", "a/../../evil", "runs/../../evil"])
def test_zip_with_dot_dot_is_rejected(tmp_path: Path, name: str) -> None:
    z = _zip(tmp_path / "b.zip", {"manifest.json": b"{}", name: b"pwned"})
    with pytest.raises(UnsafeBundleError, match=r"member = .*climbs out of the bundle") as exc:
        _open(z)
    assert exc.value.code == "unsafe_path"
    assert "\n" not in str(exc.value)
    assert not (tmp_path.parent / "evil").exists()


@pytest.mark.parametrize("name", ["/etc/evil", "C:/evil", "a\\..\\evil"])
def test_zip_with_absolute_or_windows_path_is_rejected(tmp_path: Path, name: str) -> None:
    z = _zip(tmp_path / "b.zip", {"manifest.json": b"{}", name: b"x"})
    with pytest.raises(UnsafeBundleError, match=r"absolute path|backslash"), open_bundle(z):
        pass


def test_zip_symlink_member_is_rejected(tmp_path: Path) -> None:
    z = _zip(tmp_path / "b.zip", {"manifest.json": b"{}"}, symlinks={"link": "/etc/passwd"})
    with pytest.raises(UnsafeBundleError, match=r"member = 'link': is a symbolic link") as exc:
        _open(z)
    assert exc.value.code == "link_member"


def test_zip_bomb_is_rejected(tmp_path: Path) -> None:
    # 8 MiB of zeros compress about a thousandfold.
    z = _zip(tmp_path / "bomb.zip", {"manifest.json": b"{}", "big.bin": bytes(8 << 20)})
    assert z.stat().st_size < 100_000
    bomb = r"big.bin.*expands \d+-fold.*archive bomb"
    with pytest.raises(UnsafeBundleError, match=bomb) as exc:
        _open(z)
    assert exc.value.code == "compression_bomb"


def test_limits_on_members_file_size_and_total(tmp_path: Path) -> None:
    z = _zip(tmp_path / "b.zip", {f"f{i}": b"abc" for i in range(5)})
    with pytest.raises(UnsafeBundleError, match="more than 3 members"):
        _open(z, BundleLimits(max_members=3))
    with pytest.raises(UnsafeBundleError, match="is 3 bytes, more than the limit of 2"):
        _open(z, BundleLimits(max_file_bytes=2))
    with pytest.raises(UnsafeBundleError, match="unpacks to more than 10 bytes"):
        _open(z, BundleLimits(max_total_bytes=10))


def test_tar_symlink_hardlink_and_device_are_rejected(tmp_path: Path) -> None:
    for kind, word in [(tarfile.SYMTYPE, "symbolic link"), (tarfile.LNKTYPE, "hard link")]:
        ti = tarfile.TarInfo("runs/link")
        ti.type = kind
        ti.linkname = "/etc/passwd"
        t = _tar(
            tmp_path / f"l{kind!r}.tar.gz",
            [_file_info("manifest.json", b"{}"), ti],
            {"manifest.json": b"{}"},
        )
        with pytest.raises(UnsafeBundleError, match=word), open_bundle(t):
            pass
    dev = tarfile.TarInfo("dev")
    dev.type = tarfile.CHRTYPE
    t = _tar(tmp_path / "dev.tar.gz", [dev], {})
    with pytest.raises(UnsafeBundleError, match="not a regular file or folder"), open_bundle(t):
        pass


def test_tar_dot_dot_absolute_and_bomb_are_rejected(tmp_path: Path) -> None:
    t = _tar(tmp_path / "a.tar.gz", [_file_info("../evil", b"x")], {"../evil": b"x"})
    with pytest.raises(UnsafeBundleError, match="climbs out"), open_bundle(t):
        pass
    t = _tar(tmp_path / "b.tar.gz", [_file_info("/abs", b"x")], {"/abs": b"x"})
    with pytest.raises(UnsafeBundleError, match="absolute path"), open_bundle(t):
        pass
    big = bytes(8 << 20)
    t = _tar(tmp_path / "bomb.tar.gz", [_file_info("big.bin", big)], {"big.bin": big})
    with pytest.raises(UnsafeBundleError, match="archive bomb"), open_bundle(t):
        pass


def test_good_tar_with_dot_prefix(tmp_path: Path) -> None:
    t = _tar(
        tmp_path / "b.tar.gz", [_file_info("./manifest.json", b"{}")], {"./manifest.json": b"{}"}
    )
    with open_bundle(t) as root:
        assert (root / "manifest.json").read_bytes() == b"{}"


def test_folder_with_symlink_or_hardlink_is_rejected(tmp_path: Path) -> None:
    outside = tmp_path / "secret.txt"
    outside.write_text("secret")
    b = tmp_path / "bundle"
    b.mkdir()
    (b / "manifest.json").write_text("{}")
    os.symlink(outside, b / "link.txt")
    with pytest.raises(UnsafeBundleError, match=r"file = 'link.txt': is a symbolic link"):
        scan_folder(b)
    (b / "link.txt").unlink()
    os.link(outside, b / "hard.txt")
    with pytest.raises(UnsafeBundleError, match=r"file = 'hard.txt': is a hard link"):
        _open(b)
    (b / "hard.txt").unlink()
    assert scan_folder(b) == ["manifest.json"]


def test_not_a_bundle(tmp_path: Path) -> None:
    with pytest.raises(BundleError, match="does not exist"):
        _open(tmp_path / "missing.zip")
    (tmp_path / "x.txt").write_text("x")
    with pytest.raises(BundleError, match="is not a bundle"), open_bundle(tmp_path / "x.txt"):
        pass
    (tmp_path / "bad.zip").write_bytes(b"not a zip")
    with pytest.raises(UnsafeBundleError, match="is not a readable zip archive"):
        _open(tmp_path / "bad.zip")


def test_safe_member_path() -> None:
    assert str(safe_member_path("./a/b", Path("x"))) == "a/b"
    assert str(safe_member_path("./", Path("x"))) == "."


def test_duplicate_and_special_zip_members_are_rejected(tmp_path: Path) -> None:
    z = tmp_path / "dup.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("a.txt", "1")
        with pytest.warns(UserWarning, match="Duplicate name"):
            zf.writestr("a.txt", "2")
    with pytest.raises(UnsafeBundleError, match=r"member = 'a.txt': appears twice"):
        _open(z)
    fifo = tmp_path / "fifo.zip"
    with zipfile.ZipFile(fifo, "w") as zf:
        info = zipfile.ZipInfo("pipe")
        info.external_attr = (stat.S_IFIFO | 0o644) << 16
        zf.writestr(info, "")
    with pytest.raises(UnsafeBundleError, match="is not a regular file or folder"):
        _open(fifo)


def test_nul_in_a_name_and_a_broken_tar_are_rejected(tmp_path: Path) -> None:
    with pytest.raises(UnsafeBundleError, match="NUL or backslash"):
        safe_member_path("a\x00b", tmp_path)
    (tmp_path / "bad.tar.gz").write_bytes(b"\x1f\x8b broken")
    with pytest.raises(UnsafeBundleError, match=r"is not a readable tar\.gz archive"):
        _open(tmp_path / "bad.tar.gz")


def test_a_symlink_given_as_the_bundle_is_rejected(tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.mkdir()
    os.symlink(real, tmp_path / "alias")
    with pytest.raises(UnsafeBundleError, match="alias: is a symbolic link"):
        _open(tmp_path / "alias")


def _link_info(name: str, kind: bytes, target: str) -> tarfile.TarInfo:
    ti = tarfile.TarInfo(name)
    ti.type = kind
    ti.linkname = target
    return ti


@pytest.mark.parametrize(
    ("kind", "word"), [(tarfile.SYMTYPE, "symbolic link"), (tarfile.LNKTYPE, "hard link")]
)
def test_tar_links_inside_the_bundle_are_rejected_too(
    tmp_path: Path, kind: bytes, word: str
) -> None:
    # tarfile's data filter lets a link to a member of the archive pass; a bundle has none.
    t = _tar(
        tmp_path / "l.tar.gz",
        [_file_info("manifest.json", b"{}"), _link_info("runs/copy.json", kind, "manifest.json")],
        {"manifest.json": b"{}"},
    )
    with pytest.raises(UnsafeBundleError, match=rf"member = 'runs/copy.json': is a {word}") as exc:
        _open(t)
    assert exc.value.code == "link_member"


@pytest.mark.parametrize("kind", [tarfile.FIFOTYPE, tarfile.BLKTYPE, b"Z"])
def test_tar_pipes_block_devices_and_unknown_members_are_rejected(
    tmp_path: Path, kind: bytes
) -> None:
    odd = tarfile.TarInfo("odd")
    odd.type = kind
    t = _tar(tmp_path / "odd.tar.gz", [_file_info("manifest.json", b"{}"), odd],
             {"manifest.json": b"{}"})
    with pytest.raises(UnsafeBundleError, match=r"member = 'odd': is not a regular file") as exc:
        _open(t)
    assert exc.value.code == "special_member"


def test_tar_duplicates_and_backslashes_are_rejected(tmp_path: Path) -> None:
    t = _tar(tmp_path / "dup.tar.gz", [_file_info("a", b"1"), _file_info("./a", b"2")],
             {"a": b"1", "./a": b"2"})
    with pytest.raises(UnsafeBundleError, match=r"member = './a': appears twice"):
        _open(t)
    t = _tar(tmp_path / "bs.tar.gz", [_file_info("a\\..\\b", b"1")], {"a\\..\\b": b"1"})
    with pytest.raises(UnsafeBundleError, match="NUL or backslash"):
        _open(t)


def test_tar_members_lose_special_permission_bits(tmp_path: Path) -> None:
    modes = {"setuid": 0o4755, "shared": 0o666, "locked": 0o000}
    infos = []
    for name, mode in modes.items():
        ti = _file_info(name, b"x")
        ti.mode = mode
        infos.append(ti)
    t = _tar(tmp_path / "m.tar.gz", infos, dict.fromkeys(modes, b"x"))
    with open_bundle(t) as root:
        got = {name: stat.S_IMODE((root / name).stat().st_mode) for name in modes}
    # No set-id bit, no write for group or others, and always readable by its owner.
    assert got == {"setuid": 0o755, "shared": 0o644, "locked": 0o600}
