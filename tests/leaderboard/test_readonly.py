"""``leaderboard pack`` and ``build`` into folders that may not be written: one line, exit 1,
nothing half-written, the old site intact.

The commands run in a real subprocess. The suite may run as root, which ignores mode bits; the
subprocess then drops the capabilities that let root write anywhere (CAP_DAC_OVERRIDE,
CAP_DAC_READ_SEARCH, CAP_FOWNER) from its bounding set before it starts, so that the kernel
applies the mode bits to it as to anyone.
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from pathlib import Path

import pytest
from report_world import Sweep

from mrscore.leaderboard.bundle import BundleMetadata, pack
from mrscore.leaderboard.site import build_site

_PR_CAPBSET_DROP = 24
_DAC_CAPS = (1, 2, 3)  # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER

# The CLI's own entry point, checking against the test registry instead of the shipped one.
_DRIVER = """
import sys
from pathlib import Path
import mrscore.setups.registry as registry_module
registry = registry_module.SetupDatabase(Path(sys.argv[1]))
registry_module.default_registry = lambda: registry
sys.argv = ["mrscore", *sys.argv[2:]]
from mrscore.cli import main
main()
"""


def _drop_root_overrides() -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in _DAC_CAPS:
        if libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP) failed")


def _preexec() -> object:
    """What the child runs before exec: root's overrides dropped (nothing for another user)."""
    return _drop_root_overrides if os.geteuid() == 0 else None


def _run(args: list[str], registry_root: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run(
        [sys.executable, "-c", _DRIVER, str(registry_root), *args],
        preexec_fn=_preexec(),  # type: ignore[arg-type]
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )


@pytest.fixture()
def read_only(tmp_path: Path, sweep: Sweep) -> Path:
    """An empty folder with mode 0555; skips when this machine cannot make it binding."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    probe = _run(["--help"], sweep.registry.root)
    # The CLI must start in the child (a failure here is a bug, not a machine's limit).
    assert probe.returncode == 0, probe.stderr
    test = subprocess.run(
        [sys.executable, "-c", f"open({str(folder / 'x')!r}, 'w')"],
        preexec_fn=_preexec(),  # type: ignore[arg-type]
        capture_output=True,
        check=False,
    )
    if test.returncode == 0:
        folder.chmod(0o755)
        pytest.skip("mode bits do not bind here (root's overrides could not be dropped)")
    yield folder
    folder.chmod(0o755)


def _pack_args(source: Path, out: Path) -> list[str]:
    return ["leaderboard", "pack", str(source), "--out", str(out), "--algorithm", "A",
            "--version", "1", "--authors", "X", "--select", "frontier+greedy"]


def _one_error_line(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr  # no traceback
    assert lines[0].startswith("mrscore: error: ")
    return lines[0]


@pytest.mark.parametrize("name", ["b", "b.zip", "b.tar.gz", "sub/b"])
def test_pack_into_a_read_only_folder(sweep: Sweep, read_only: Path, name: str) -> None:
    line = _one_error_line(_run(_pack_args(sweep.out, read_only / name), sweep.registry.root))
    assert "cannot be written (Permission denied)" in line
    assert list(read_only.iterdir()) == []


def test_build_into_a_read_only_folder(sweep: Sweep, read_only: Path, tmp_path: Path) -> None:
    bundle = pack(sweep.out, tmp_path / "b", BundleMetadata(algorithm="A", version="1",
                                                           authors=("X",)),
                  select="frontier+greedy")
    result = _run(["leaderboard", "build", str(bundle), "--out", str(read_only / "site")],
                  sweep.registry.root)
    assert "cannot be written (Permission denied)" in _one_error_line(result)
    assert list(read_only.iterdir()) == []


def test_a_read_only_site_is_left_as_it_was(
    sweep: Sweep, read_only: Path, tmp_path: Path
) -> None:
    meta = BundleMetadata(algorithm="A", version="1", authors=("X",))
    bundle = pack(sweep.out, tmp_path / "b", meta, select="frontier+greedy")
    site = tmp_path / "site"
    build_site([bundle], site, registry=sweep.registry)
    before = {p.relative_to(site): p.read_bytes() for p in site.rglob("*") if p.is_file()}
    site.chmod(0o555)
    try:
        other = pack(sweep.out, tmp_path / "c", meta, select="frontier+probabilistic")
        result = _run(["leaderboard", "build", str(bundle), str(other), "--out", str(site)],
                      sweep.registry.root)
        line = _one_error_line(result)
        assert f"{site}: cannot be written (Permission denied)" in line
    finally:
        site.chmod(0o755)
    after = {p.relative_to(site): p.read_bytes() for p in site.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b", "c", "ro", "site"]
