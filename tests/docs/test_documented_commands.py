"""The documentation runs: every command and Python example of the pages, as written.

Each page (``README.md`` and every ``docs/*.md``) is read by :mod:`doc_blocks` into steps,
in page order: commands of ```` ```console ```` blocks (``$ ...`` lines) and of plain/bash
blocks (lines starting with ``mrscore``, ``pip``, ``python``, ...), and ```` ```python ````
blocks. A page's steps run one after the other in a fresh folder holding a copy of the
repository's ``docs/`` (the pages say "from the repository's root": ``docs/examples/...``
resolves there, and whatever the commands write stays in the temporary folder). Commands run
through ``bash`` with this tree's ``mrscore`` first on ``PYTHONPATH``; Python blocks run in
one interpreter per page, sharing one namespace as a reader's session would.

A step fails the page when a command exits non-zero (or exits 0 where its documented output
is ``mrscore: error: ...``), or a Python block raises.

**Shrinking long commands.** With ``MRSCORE_DOCS_QUICK=1`` (what this module sets when the
variable is unset; ``MRSCORE_DOCS_QUICK=0`` runs every command as written, which takes hours
for the sweeps) the commands are shrunk through their real options, and the pages stay
untouched (see :func:`shrink`):

- ``mrscore run`` (unless ``--list``, or documented to fail): ``--runs 1``; a ``--where
  n=VALUES`` keeps its first value only; a sweep without a ``--where`` on an axis gets
  ``--where terrain=maze`` / ``--where n=1``; ``--max-wall-s 5`` bounds each run's wall
  clock (such a run ends ``failed`` and is scored and kept like any other);
- ``mrscore leaderboard check`` / ``build``: ``--min-runs 1``, for the one run per setup;
- Python blocks: the simulator's ``simulate`` gets ``max_wall_s=5`` unless the block gives it.

A run cut by ``--max-wall-s`` stops at a simulated time that depends on the machine's speed
(and on the simulator's one-time compilation in a fresh environment), so quick mode checks
what every run gives whatever its length: exit codes and documented error lines, never
the numbers a shrunk run prints.

**Skipped steps** say why (:data:`SKIP_ALWAYS` for whole kinds of command, :data:`SKIPS` for
commands that name a reader's own files or a cluster): they are listed in the test report.
``test_every_skip_names_a_documented_step`` keeps the skip table from going stale, and
``test_a_misspelled_option_fails_the_page`` shows that a broken command fails a page.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from doc_blocks import Step, page_steps, read_steps

REPO = Path(__file__).resolve().parents[2]
PAGES = ["README.md", *sorted(str(p.relative_to(REPO)) for p in (REPO / "docs").glob("*.md"))]
QUICK_WALL_S = 5

#: Kinds of command never run by the test suite, with the reason.
SKIP_ALWAYS: list[tuple[str, str]] = [
    (r"^pip install\b", "installs the package: CI installs it before the tests run"),
    (r"^apt-get\b", "installs system packages: CI installs them before the tests run"),
    (r"^python -m pytest\b", "runs the test suite, which this test is part of"),
    (r"^taskset\b|benchmarks/", "a benchmark: minutes of measurements, run by hand"),
    (r"^(rosbag|ros2) ", "records a ROS system: needs the robots and a ROS installation"),
]

#: Documented steps that cannot run here: (page, text the step contains) -> reason.
SKIPS: dict[tuple[str, str], str] = {
    ("docs/adapters.md", "--bag run.bag --profile explore_lite"): (
        "the reader's own bag; the same command on the shipped sample is in docs/tutorial.md"
    ),
    ("docs/adapters.md", "my_setup.yaml --map final_map.yaml"): (
        "the reader's own files; the same command on the shipped sample is in docs/tutorial.md"
    ),
    ("docs/adapters.md", "tb3_cartographer.yaml"): "the reader's own profile and recording",
    ("docs/adapters.md", 'bags=["run.bag"], profile=load_profile("stage")'): (
        "the reader's own Stage recording and files"
    ),
    ("docs/leaderboard.md", "--explorer my_explorer"): (
        "the reader's own explorer, registered by their module (docs/baselines.md)"
    ),
    ("docs/leaderboard.md", "pack out/maze"): "packs the runs of the reader's own explorer",
    ("docs/leaderboard.md", "check my-submission.zip"): "checks the reader's own bundle",
    ("docs/leaderboard.md", "pack runs.yaml"): "the reader's own runs file and logs",
    ("docs/leaderboard.md", "build bundles/*.zip"): (
        "the reader's bundles; docs/tutorial.md builds a site from two"
    ),
    ("docs/running.md", "my-room.setup.yaml"): "the reader's own setup",
    ("docs/running.md", "--out /data/shared/paper2015"): (
        "shows a refused folder; whether /data/shared is writable depends on the machine"
    ),
    ("docs/running.md", "SLURMCluster"): "needs a SLURM cluster and dask-jobqueue",
    ("docs/running.md", "dask scheduler --scheduler-file"): "starts a cluster's scheduler",
    ("docs/running.md", "dask worker --scheduler-file"): "starts a cluster's workers",
    ("docs/running.md", '--scheduler "$(python'): "needs the cluster started above",
    ("docs/reference_setups.md", "mrscore.setups.generators"): (
        "regenerates the shipped reference database (its own tests check it)"
    ),
}

#: Names a page's Python blocks use without defining them, as a reader has them at hand.
CONTEXT: dict[str, str] = {
    "docs/baselines.md": (
        "import mrscore\n"
        'setup = mrscore.load_setup("docs/examples/two-rooms/two-rooms.setup.yaml")\n'
    ),
    # the results folder the page's build_report names, made by a short run of a small setup
    "docs/reports.md": textwrap.dedent(
        """\
        import re
        from pathlib import Path
        from mrscore.runner import RunOptions, run
        _page = Path("docs/reports.md").read_text()
        _out = re.search(r'build_report\\(Path\\("([^"]+)"\\)', _page).group(1)
        run("docs/examples/two-rooms/two-rooms.setup.yaml",
            RunOptions(out_dir=Path(_out), runs=1, workers=1, progress=False, max_wall_s=5))
        """
    ),
}

_QUICK_PRELUDE = textwrap.dedent(
    f"""\
    import functools
    import mrscore.sim

    _simulate = mrscore.sim.simulate

    @functools.wraps(_simulate)
    def _quick(*args, **kwargs):
        kwargs.setdefault("max_wall_s", {QUICK_WALL_S})
        return _simulate(*args, **kwargs)

    mrscore.sim.simulate = _quick
    """
)


def quick() -> bool:
    return os.environ.get("MRSCORE_DOCS_QUICK", "1") != "0"


def skip_reason(step: Step) -> str | None:
    if step.kind == "command":
        for pattern, reason in SKIP_ALWAYS:
            if re.search(pattern, step.text):
                return reason
    for (page, needle), reason in SKIPS.items():
        if page == step.page and needle in step.text:
            return reason
    return None


def _set_option(words: list[str], option: str, value: str) -> list[str]:
    out, i = [], 0
    while i < len(words):
        if words[i] == option and i + 1 < len(words):
            i += 2
            continue
        out.append(words[i])
        i += 1
    return [*out, option, value]


def shrink(command: str) -> str:
    """``command`` with the quick options of the module docstring (unchanged when none apply)."""
    words = shlex.split(command, comments=True)
    if words[:2] == ["mrscore", "run"] and "--list" not in words:
        words = _set_option(words, "--runs", "1")
        axes = set()
        for i, word in enumerate(words[:-1]):
            if word == "--where":
                axis, _, values = words[i + 1].partition("=")
                axes.add(axis)
                if axis == "n":
                    words[i + 1] = "n=" + re.split(r"[,.]", values)[0]
        target = words[2]
        if "sweep" in target:
            words += [] if "terrain" in axes else ["--where", "terrain=maze"]
            words += [] if "n" in axes else ["--where", "n=1"]
        if "--max-wall-s" not in words:
            words += ["--max-wall-s", str(QUICK_WALL_S)]
        return shlex.join(words)
    if words[:2] == ["mrscore", "leaderboard"] and words[2:3] in (["check"], ["build"]):
        return shlex.join(_set_option(words, "--min-runs", "1"))
    return command


def workspace(root: Path) -> Path:
    """A fresh folder that looks like the repository's root to the pages: a copy of docs/."""
    shutil.copytree(REPO / "docs", root / "docs", ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    env.setdefault("MRSCORE_DOCS_QUICK", "1")
    env["COLUMNS"] = "160"
    return env


def _tail(text: str, lines: int = 6) -> str:
    return " | ".join(text.strip().splitlines()[-lines:])


def run_command(step: Step, cwd: Path) -> str | None:
    """Run one command step; the failure as one line, or None."""
    command = shrink(step.text) if quick() and not step.expect_error else step.text
    bindir = str(Path(sys.executable).parent)
    env = _env()
    env["PATH"] = os.pathsep.join([bindir, env.get("PATH", "")])
    done = subprocess.run(
        ["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True, check=False
    )
    if step.expect_error:
        if done.returncode == 1 and "mrscore: error:" in done.stderr:
            return None
        return f"{step.where()}: `{command}` should fail with one error line, got exit " + (
            f"{done.returncode}: {_tail(done.stderr or done.stdout)}"
        )
    if done.returncode != 0:
        return f"{step.where()}: `{command}` exited {done.returncode}: " + _tail(
            done.stderr or done.stdout
        )
    return None


def run_python(page: str, blocks: list[Step], cwd: Path) -> str | None:
    """Run a page's Python blocks in one interpreter and namespace; the failure, or None."""
    script = cwd / f"_{Path(page).stem}_examples.py"
    parts = [_QUICK_PRELUDE if quick() else "", CONTEXT.get(page, "")]
    parts += [f"# {b.where()}\n_where = {b.where()!r}\n{b.text}" for b in blocks]
    script.write_text("\n".join(parts), encoding="utf-8")
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=cwd,
        env=_env(),
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        return f"{page}: a Python example raised: {_tail(done.stderr, 4)}"
    return None


def run_steps(steps: list[Step], cwd: Path) -> tuple[list[str], list[str]]:
    """Run ``steps`` in order in ``cwd``: (failures, skipped steps with their reasons).

    Python blocks of a page run together at the place of the page's last Python block.
    """
    failures: list[str] = []
    skipped: list[str] = []
    runnable = []
    for step in steps:
        reason = skip_reason(step)
        if reason is None:
            runnable.append(step)
        else:
            skipped.append(f"{step.where()}: {reason}")
    last_python = max((i for i, s in enumerate(runnable) if s.kind == "python"), default=-1)
    for i, step in enumerate(runnable):
        if step.kind == "command":
            failure = run_command(step, cwd)
        elif i == last_python:
            blocks = [s for s in runnable if s.kind == "python"]
            failure = run_python(step.page, blocks, cwd)
        else:
            continue
        if failure:
            failures.append(failure)
            break  # later steps depend on this one
    return failures, skipped


def _page_ids() -> list[str]:
    return [p for p in PAGES if read_steps(REPO / p, p)]


@pytest.mark.slow
@pytest.mark.parametrize("page", _page_ids())
def test_page_runs_as_written(page: str, tmp_path: Path) -> None:
    failures, skipped = run_steps(read_steps(REPO / page, page), workspace(tmp_path))
    for line in skipped:
        print("skipped", line)
    assert not failures, failures[0]


def _tutorial_section(title: str) -> str:
    text = (REPO / "docs/tutorial.md").read_text(encoding="utf-8")
    start = text.index(title)
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def test_a_misspelled_option_fails_the_page(tmp_path: Path) -> None:
    section = _tutorial_section("## 5. Score your own robots")
    assert section.count("--trajectory robot_1=") == 1
    good = page_steps("docs/tutorial.md", section)
    broken = page_steps(
        "docs/tutorial.md", section.replace("--trajectory robot_1=", "--trajectroy robot_1=")
    )
    root = workspace(tmp_path)
    assert run_steps(good, root) == ([], [])
    failures, _ = run_steps(broken, root)
    assert len(failures) == 1
    assert "--trajectroy" in failures[0] and failures[0].startswith("docs/tutorial.md:")


def test_a_command_documented_to_fail_must_fail(tmp_path: Path) -> None:
    page = "```console\n$ mrscore validate docs/examples\nmrscore: error: it fails\n```\n"
    steps = page_steps("docs/x.md", page)
    assert [s.expect_error for s in steps] == [True]
    failures, _ = run_steps(steps, workspace(tmp_path))
    assert len(failures) == 1 and "should fail" in failures[0]


def test_every_skip_names_a_documented_step() -> None:
    steps = [s for p in PAGES for s in read_steps(REPO / p, p)]
    for (page, needle), reason in SKIPS.items():
        assert reason, (page, needle)
        assert any(s.page == page and needle in s.text for s in steps), (page, needle)


def test_the_tutorial_runs_without_a_skip() -> None:
    """The tutorial is the page a new user follows: none of its commands may be skipped."""
    steps = read_steps(REPO / "docs/tutorial.md", "docs/tutorial.md")
    assert len(steps) >= 15
    assert [s.where() for s in steps if skip_reason(s)] == []


def test_shrink_uses_real_options_only() -> None:
    # hand-written expectations: the options the module docstring names, nothing else
    assert shrink(
        "mrscore run paper2015/sweep-v1 --where terrain=maze --where n=1..8 --runs 5"
    ) == ("mrscore run paper2015/sweep-v1 --where terrain=maze --where n=1 --runs 1 --max-wall-s 5")
    assert shrink("mrscore run paper2015/sweep-v1 --out results/p --resume  # later") == (
        "mrscore run paper2015/sweep-v1 --out results/p --resume --runs 1"
        " --where terrain=maze --where n=1 --max-wall-s 5"
    )
    assert shrink("mrscore run paper2015/sweep-v1 --where n=1..4 --list") == (
        "mrscore run paper2015/sweep-v1 --where n=1..4 --list"
    )
    assert (
        shrink("mrscore leaderboard check a.zip") == "mrscore leaderboard check a.zip --min-runs 1"
    )
    assert shrink("mrscore setups list") == "mrscore setups list"
