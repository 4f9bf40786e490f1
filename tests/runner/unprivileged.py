"""Commands run by a process that the permission bits of files apply to.

Root ignores the mode bits (``CAP_DAC_OVERRIDE``), so a test that makes a folder read-only
proves nothing as root. :func:`run_unprivileged` runs a command so that the bits hold: as
it is for an ordinary user, and for root with the capabilities that bypass them removed
from the child's bounding set (the child stays root, so it can still read an interpreter
installed in root's home, but a folder of mode 0o555 is read-only to it).
:func:`require_mode_bits` skips a test, with the reason, where neither works.
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pytest

_PR_CAPBSET_DROP = 24
#: CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER: bypass of read, write and owner checks.
_BYPASS_CAPS = (1, 2, 3)


def _drop_bypass_capabilities() -> None:  # runs in the child, between fork and exec
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in _BYPASS_CAPS:
        if libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP) failed")


def _preexec() -> Callable[[], None] | None:
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        return None
    return _drop_bypass_capabilities


def run_unprivileged(
    command: Sequence[str | os.PathLike[str]], **kwargs: Any
) -> subprocess.CompletedProcess[str]:
    """``subprocess.run(command)`` in a process that the permission bits apply to (text
    output captured)."""
    return subprocess.run(
        [str(c) for c in command],
        preexec_fn=_preexec(),
        capture_output=True,
        text=True,
        check=False,
        **kwargs,
    )


def require_mode_bits(folder: Path) -> None:
    """Skip the test unless a process of :func:`run_unprivileged` is refused to write the
    read-only ``folder`` (mode 0o555): a platform without POSIX mode bits, or root in a
    container that may not drop capabilities."""
    if sys.platform == "win32":
        pytest.skip("no POSIX permission bits on Windows")
    probe = folder / "probe"
    try:
        proc = run_unprivileged(
            [sys.executable, "-c", "import sys; open(sys.argv[1], 'w')", str(probe)]
        )
    except (OSError, subprocess.SubprocessError) as exc:
        pytest.skip(f"cannot start a process without the capabilities that bypass mode bits: {exc}")
    if proc.returncode == 0 or probe.exists():
        probe.unlink(missing_ok=True)
        pytest.skip("a child process still writes a read-only folder (mode bits are bypassed)")
    # Any other failure of the probe is a bug of the test set-up, not a limit of the machine.
    assert "PermissionError" in proc.stderr, proc.stderr


def read_only(folder: Path) -> Path:
    """Create ``folder`` and make it read-only (mode 0o555); returns it."""
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o555)
    return folder
