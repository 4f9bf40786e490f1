"""The cold-cache detection behind the "compiling, first run only" line."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from mrscore.sim.kernels import COMPILING_MESSAGE

KERNEL = """
import numba

@numba.njit(cache=True)
def twice(x):
    return 2 * x
"""

CHECK = """
import sys
sys.path.insert(0, sys.argv[1])
import tiny_kernel
from mrscore.sim.kernels import cached_kernels, cold_kernels
kernels = cached_kernels(tiny_kernel)
print("before", cold_kernels(kernels))
if sys.argv[2] == "call":
    tiny_kernel.twice(3)
    print("after", cold_kernels(kernels))
"""


def _python(code: str, *args: str, cache_dir: Path) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code), *args],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return done.stdout + done.stderr


def test_a_kernel_is_cold_until_compiled_and_stays_warm_on_disk(tmp_path: Path) -> None:
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "tiny_kernel.py").write_text(KERNEL)
    cache = tmp_path / "cache"
    first = _python(CHECK, str(tmp_path / "src"), "call", cache_dir=cache)
    assert first.splitlines() == ["before ['twice']", "after []"]
    # A new process finds the compilation in the cache directory.
    second = _python(CHECK, str(tmp_path / "src"), "look", cache_dir=cache)
    assert second.splitlines() == ["before []"]
    assert any(p.suffix == ".nbi" for p in cache.rglob("*"))


def test_a_stale_index_counts_as_cold(tmp_path: Path) -> None:
    (tmp_path / "src").mkdir()
    source = tmp_path / "src" / "tiny_kernel.py"
    source.write_text(KERNEL)
    cache = tmp_path / "cache"
    _python(CHECK, str(tmp_path / "src"), "call", cache_dir=cache)
    # An edited source (another size and time stamp) makes numba recompile.
    source.write_text(KERNEL + "\n# edited\n")
    os.utime(source, (1e9, 1e9))
    again = _python(CHECK, str(tmp_path / "src"), "look", cache_dir=cache)
    assert again.splitlines() == ["before ['twice']"]


def test_the_simulator_announces_a_cold_cache_once(tmp_path: Path) -> None:
    code = """
    import io
    from mrscore.sim.kernels import announce_compilation
    out = io.StringIO()
    print(announce_compilation(out), announce_compilation(out))
    print(out.getvalue(), end="")
    """
    printed = _python(code, cache_dir=tmp_path / "empty")
    assert printed.splitlines() == ["True False", COMPILING_MESSAGE]


def test_a_pool_worker_leaves_the_announcement_to_its_parent(tmp_path: Path) -> None:
    code = """
    import io
    import multiprocessing
    from mrscore.sim.kernels import announce_compilation

    def child(queue):
        out = io.StringIO()
        queue.put((announce_compilation(out), out.getvalue()))

    if __name__ == "__main__":
        context = multiprocessing.get_context("spawn")
        queue = context.Queue()
        worker = context.Process(target=child, args=(queue,))
        worker.start()
        print(queue.get())
        worker.join()
    """
    script = tmp_path / "pool.py"
    script.write_text(textwrap.dedent(code))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty")}
    done = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, check=True
    )
    assert done.stdout.splitlines() == ["(False, '')"]


def test_the_line_goes_to_a_terminal_not_to_a_pipe(tmp_path: Path) -> None:
    import pty

    code = "from mrscore.sim.kernels import announce_compilation; print(announce_compilation())"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty")}
    piped = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert (piped.stdout, piped.stderr) == ("False\n", "")
    terminal, child_end = pty.openpty()
    try:
        done = subprocess.run(
            [sys.executable, "-c", code],
            env=env,
            stdout=subprocess.PIPE,
            stderr=child_end,
            text=True,
            check=True,
        )
        os.close(child_end)
        child_end = -1
        shown = os.read(terminal, 4096).decode()
    finally:
        os.close(terminal)
        if child_end >= 0:
            os.close(child_end)
    assert done.stdout == "True\n"
    assert shown.strip() == COMPILING_MESSAGE
