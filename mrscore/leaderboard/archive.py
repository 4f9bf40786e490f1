"""Opening untrusted submission bundles: a folder, a ``.zip`` or a ``.tar.gz``; and the paths
and hashes of their files.

Nothing in a bundle may reach outside it. Every member of an archive is checked before any is
extracted: no absolute path, no ``..``, no drive letter or backslash, no symbolic or hard
link, no device or pipe, no duplicate; member count, single-file size, total size and
compression ratio are bounded (archive bombs). A tar archive is extracted by ``tarfile`` under
its ``data`` extraction filter (:func:`tarfile.data_filter`: no member or link outside the
folder, no special file, no ownership or unsafe permission bits), which every member passes
before any is written; the rules above that the filter does not make (no links at all, no
absolute names, no duplicates, the limits) are checked on top. Zip members have no such
filter: each is checked here and its bytes copied into the fresh temporary folder, with the
byte counts enforced while copying. Folders get the same checks on the files they hold
(``lstat``: links are refused, not followed).
"""

from __future__ import annotations

import hashlib
import os
import posixpath
import re
import shutil
import stat
import tarfile
import tempfile
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import IO

from mrscore.errors import BundleError, problem

MANIFEST_FILE = "manifest.json"
ARCHIVE_SUFFIXES = (".zip", ".tar.gz", ".tgz")

_DRIVE = re.compile(r"^[A-Za-z]:")
_CHUNK = 1 << 20


class UnsafeBundleError(BundleError):
    """A bundle breaks a safety rule; ``code`` names the rule (for machine-readable reports)."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class BundleLimits:
    """Size bounds of a bundle.

    Attributes:
        max_members: most files and folders in the bundle.
        max_file_bytes: largest single file, uncompressed.
        max_total_bytes: largest sum of all files, uncompressed.
        max_ratio: largest uncompressed/compressed size ratio of a member (zip) or of the
            whole archive (tar.gz), checked once more than ``ratio_floor_bytes`` are involved
            (small files such as JSON compress well without being bombs).
        ratio_floor_bytes: size below which the ratio is not checked.
    """

    max_members: int = 20_000
    max_file_bytes: int = 1 << 30
    max_total_bytes: int = 4 << 30
    max_ratio: float = 200.0
    ratio_floor_bytes: int = 1 << 20


DEFAULT_LIMITS = BundleLimits()


def is_archive(path: Path) -> bool:
    """True when ``path``'s name ends like an archive mrscore reads."""
    return path.name.lower().endswith(ARCHIVE_SUFFIXES)


def safe_member_path(name: str, bundle: Path) -> PurePosixPath:
    """The relative path of archive member ``name``, or :class:`UnsafeBundleError`.

    Leading ``./`` components are dropped; empty results (the archive root) are returned as
    ``PurePosixPath(".")``.
    """
    shown = name if len(name) <= 120 else name[:117] + "..."
    if "\x00" in name or "\\" in name:
        raise UnsafeBundleError("unsafe_path", problem(
            bundle, "member", shown, "has a NUL or backslash in its name",
            "use plain relative paths with forward slashes"))
    if name.startswith("/") or _DRIVE.match(name):
        raise UnsafeBundleError("unsafe_path", problem(
            bundle, "member", shown, "is an absolute path",
            "store members relative to the bundle's root"))
    parts = [p for p in name.split("/") if p not in ("", ".")]
    if ".." in parts:
        raise UnsafeBundleError("unsafe_path", problem(
            bundle, "member", shown, "climbs out of the bundle with '..'",
            "store members relative to the bundle's root without '..'"))
    return PurePosixPath(*parts) if parts else PurePosixPath(".")



def plain_member_path(rel: str) -> str | None:
    """``rel`` when it is a plain relative path inside the bundle (no ``..``, ``./``, empty
    part or backslash; not the root itself), else None."""
    try:
        p = safe_member_path(rel, Path("."))
    except UnsafeBundleError:
        return None
    return None if str(p) == "." or p.as_posix() != rel else rel


def inside_bundle(rel: str) -> str | None:
    """``rel`` normalised, or None when it is absolute or climbs out of the bundle."""
    if rel.startswith("/") or "\\" in rel or "\x00" in rel:
        return None
    norm = posixpath.normpath(rel)
    return None if norm == ".." or norm.startswith("../") else norm


def referenced_path(from_file: str, ref: object) -> str | None:
    """The bundle path of the file that bundle file ``from_file`` names as ``ref`` (a path
    relative to its folder, as a map YAML names its image), or None when ``ref`` is not a
    string or leaves the bundle."""
    if not isinstance(ref, str):
        return None
    return inside_bundle(posixpath.join(posixpath.dirname(from_file), ref))


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes, read afresh (never cached: bundles are untrusted)."""
    with path.open("rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


class _Budget:
    """Counts members and bytes against the limits."""

    def __init__(self, bundle: Path, limits: BundleLimits) -> None:
        self.bundle = bundle
        self.limits = limits
        self.members = 0
        self.total = 0

    def member(self, name: str, size: int) -> None:
        self.members += 1
        if self.members > self.limits.max_members:
            raise UnsafeBundleError("too_many_members", problem(
                self.bundle, None, None,
                f"has more than {self.limits.max_members} members",
                "split the submission or drop files that are not needed"))
        if size > self.limits.max_file_bytes:
            raise UnsafeBundleError("file_too_large", problem(
                self.bundle, "member", name,
                f"is {size} bytes, more than the limit of {self.limits.max_file_bytes}",
                "thin the logs (fewer map snapshots) or split the submission"))
        self.total += size
        if self.total > self.limits.max_total_bytes:
            raise UnsafeBundleError("bundle_too_large", problem(
                self.bundle, None, None,
                f"unpacks to more than {self.limits.max_total_bytes} bytes",
                "thin the logs or split the submission"))

    def ratio(self, name: str, uncompressed: int, compressed: int) -> None:
        if uncompressed <= self.limits.ratio_floor_bytes:
            return
        ratio = uncompressed / max(compressed, 1)
        if ratio > self.limits.max_ratio:
            raise UnsafeBundleError("compression_bomb", problem(
                self.bundle, "member", name,
                f"expands {ratio:.0f}-fold ({compressed} to {uncompressed} bytes), more than "
                f"the limit of {self.limits.max_ratio:g}; refusing a possible archive bomb",
                "store incompressible data or fewer padding bytes"))


def _copy_bounded(src: IO[bytes], dest: Path, expected: int, name: str, bundle: Path) -> None:
    """Copy at most ``expected`` bytes; more means the archive lied about the member's size."""
    written = 0
    with dest.open("xb") as out:
        while True:
            chunk = src.read(_CHUNK)
            if not chunk:
                break
            written += len(chunk)
            if written > expected:
                raise UnsafeBundleError("size_mismatch", problem(
                    bundle, "member", name, f"holds more than its declared {expected} bytes",
                    "rebuild the archive"))
            out.write(chunk)
    if written != expected:
        raise UnsafeBundleError("size_mismatch", problem(
            bundle, "member", name, f"holds {written} bytes, not its declared {expected}",
            "rebuild the archive"))


def _target(root: Path, rel: PurePosixPath) -> Path:
    dest = root.joinpath(*rel.parts)
    # Belt and braces after the name checks: the resolved path must stay under the root.
    if not dest.resolve().is_relative_to(root.resolve()):
        raise UnsafeBundleError("unsafe_path", problem(root, "member", str(rel),
                                                       "escapes the bundle"))
    return dest


#: The member rules both archive formats share: (what the member is, what to do).
_MEMBER_RULES = {
    "link_member": ("is a symbolic link", "store the file itself, not a link"),
    "special_member": ("is not a regular file or folder", "store only regular files"),
    "duplicate_member": ("appears twice", "rebuild the archive"),
}


def _refused(code: str, bundle: Path, name: str, what: str | None = None) -> UnsafeBundleError:
    """The error for archive member ``name`` breaking rule ``code`` of :data:`_MEMBER_RULES`
    (``what`` in place of the rule's own words)."""
    said, fix = _MEMBER_RULES[code]
    return UnsafeBundleError(code, problem(bundle, "member", name, what or said, fix))


def _zip_members(bundle: Path, zf: zipfile.ZipFile, limits: BundleLimits) -> list[
    tuple[zipfile.ZipInfo, PurePosixPath]
]:
    budget = _Budget(bundle, limits)
    seen: set[PurePosixPath] = set()
    out: list[tuple[zipfile.ZipInfo, PurePosixPath]] = []
    total_compressed = 0
    for info in zf.infolist():
        rel = safe_member_path(info.filename, bundle)
        mode = (info.external_attr >> 16) & 0xFFFF
        kind = stat.S_IFMT(mode)
        if kind == stat.S_IFLNK:
            raise _refused("link_member", bundle, info.filename)
        if kind not in (0, stat.S_IFREG, stat.S_IFDIR):
            raise _refused("special_member", bundle, info.filename)
        if rel in seen and not info.is_dir():
            raise _refused("duplicate_member", bundle, info.filename)
        seen.add(rel)
        budget.member(info.filename, info.file_size)
        budget.ratio(info.filename, info.file_size, info.compress_size)
        total_compressed += info.compress_size
        out.append((info, rel))
    budget.ratio("(all members)", budget.total, total_compressed)
    return out


def _unreadable(bundle: Path, exc: BaseException, archive_format: str) -> UnsafeBundleError:
    """The error for an archive that failed while being extracted: a member written twice
    (the file already exists) or an archive that cannot be read."""
    if isinstance(exc, FileExistsError):
        return _refused("duplicate_member", bundle, str(exc.filename))
    return UnsafeBundleError("bad_archive", problem(
        bundle, None, None, f"is not a readable {archive_format} archive ({exc})",
        "rebuild it with 'mrscore leaderboard pack'"))


def _extract_zip(bundle: Path, dest: Path, limits: BundleLimits) -> None:
    try:
        with zipfile.ZipFile(bundle) as zf:
            for info, rel in _zip_members(bundle, zf, limits):
                if rel == PurePosixPath("."):
                    continue
                target = _target(dest, rel)
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                with zf.open(info) as src:
                    _copy_bounded(src, target, info.file_size, info.filename, bundle)
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError) as exc:
        raise _unreadable(bundle, exc, "zip") from None


def _data_filtered(bundle: Path, member: tarfile.TarInfo, dest: Path) -> tarfile.TarInfo:
    """``member`` as the ``data`` extraction filter passes it, or the rule it breaks."""
    try:
        return tarfile.data_filter(member, str(dest))
    except tarfile.SpecialFileError:
        raise _refused("special_member", bundle, member.name) from None
    except tarfile.FilterError:  # a path that leads out of the folder
        raise UnsafeBundleError("unsafe_path", problem(
            bundle, "member", member.name, "escapes the bundle",
            "store members relative to the bundle's root without '..'")) from None


def _tar_members(
    bundle: Path, tf: tarfile.TarFile, dest: Path, limits: BundleLimits
) -> list[tarfile.TarInfo]:
    """Every member of ``tf``, checked and as the ``data`` filter extracts it into ``dest``."""
    budget = _Budget(bundle, limits)
    compressed = bundle.stat().st_size
    seen: set[PurePosixPath] = set()
    out: list[tarfile.TarInfo] = []
    # Headers are read one by one so that a bomb is stopped by the budget after at most the
    # limit's worth of decompression, instead of after reading the whole stream.
    while (member := tf.next()) is not None:
        # The filter strips a leading '/' and lets links inside the folder pass; a bundle
        # has neither.
        rel = safe_member_path(member.name, bundle)
        if member.issym() or member.islnk():
            raise _refused("link_member", bundle, member.name,
                           None if member.issym() else "is a hard link")
        checked = _data_filtered(bundle, member, dest)
        if rel in seen and not member.isdir():
            raise _refused("duplicate_member", bundle, member.name)
        seen.add(rel)
        budget.member(member.name, member.size)
        budget.ratio("(all members)", budget.total, compressed)
        out.append(checked)
    return out


def _extract_tar(bundle: Path, dest: Path, limits: BundleLimits) -> None:
    if not hasattr(tarfile, "data_filter"):  # Python before 3.11.4
        raise BundleError(problem(bundle, None, None, "cannot be opened safely by this Python "
                                  "(no tarfile extraction filters)",
                                  "use Python 3.11.4 or newer, or a .zip or folder bundle"))
    try:
        with tarfile.open(bundle, "r:*") as tf:
            tf.extractall(dest, members=_tar_members(bundle, tf, dest, limits), filter="data")
    except (tarfile.TarError, EOFError, OSError) as exc:
        raise _unreadable(bundle, exc, "tar.gz") from None


def scan_folder(root: Path, limits: BundleLimits = DEFAULT_LIMITS) -> list[str]:
    """The files of folder bundle ``root`` as sorted relative POSIX paths.

    Raises:
        UnsafeBundleError: on a symbolic link, a hard-linked file (it may be a view of a file
            outside the bundle), a device or pipe, or when a limit is exceeded.
    """
    budget = _Budget(root, limits)
    files: list[str] = []
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in sorted(dirnames) + sorted(filenames):
            path = Path(dirpath) / name
            rel = path.relative_to(root).as_posix()
            st = path.lstat()
            if stat.S_ISLNK(st.st_mode):
                raise UnsafeBundleError("link_member", problem(
                    root, "file", rel, "is a symbolic link",
                    "copy the file itself into the bundle"))
            if stat.S_ISDIR(st.st_mode):
                budget.member(rel, 0)
                continue
            if not stat.S_ISREG(st.st_mode):
                raise UnsafeBundleError("special_member", problem(
                    root, "file", rel, "is not a regular file or folder",
                    "keep only regular files in the bundle"))
            if st.st_nlink > 1:
                raise UnsafeBundleError("link_member", problem(
                    root, "file", rel, "is a hard link (it has other names)",
                    "copy the file instead of linking it"))
            budget.member(rel, st.st_size)
            files.append(rel)
    return sorted(files)


def _single_top_folder(root: Path) -> Path:
    """Archives made with ``zip -r bundle.zip bundle/`` hold one top folder: use it."""
    if (root / MANIFEST_FILE).exists():
        return root
    entries = list(root.iterdir())
    if len(entries) == 1 and entries[0].is_dir() and (entries[0] / MANIFEST_FILE).exists():
        return entries[0]
    return root


@contextmanager
def open_bundle(path: Path, limits: BundleLimits = DEFAULT_LIMITS) -> Iterator[Path]:
    """The root folder of bundle ``path`` for the duration of the ``with`` block.

    A folder is checked (:func:`scan_folder`) and used in place; an archive is checked member
    by member and extracted into a fresh temporary folder, removed afterwards.

    Raises:
        UnsafeBundleError: if the bundle breaks a safety rule or a limit, or cannot be read.
        BundleError: if ``path`` does not exist or is neither a folder nor an archive.
    """
    path = Path(path)
    if path.is_symlink():
        raise UnsafeBundleError("link_member", problem(path, None, None, "is a symbolic link",
                                                       "give the bundle itself"))
    if path.is_dir():
        scan_folder(path, limits)
        yield path
        return
    if not path.is_file():
        raise BundleError(problem(path, None, None, "does not exist",
                                  "give a bundle folder, .zip or .tar.gz"))
    if not is_archive(path):
        raise BundleError(problem(path, None, None, "is not a bundle",
                                  "give a bundle folder, a .zip or a .tar.gz file"))
    tmp = Path(tempfile.mkdtemp(prefix="mrscore-bundle-"))
    try:
        if path.name.lower().endswith(".zip"):
            _extract_zip(path, tmp, limits)
        else:
            _extract_tar(path, tmp, limits)
        yield _single_top_folder(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
