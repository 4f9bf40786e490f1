"""Read the commands and Python examples out of the documentation's Markdown pages.

A page's fenced blocks are read in page order:

- ```` ```console ```` blocks: every line starting with ``$ `` is a command (a line ending in
  ``\\`` goes on in the next one); the other lines are its output. A command whose output
  starts with ``mrscore: error:`` is documented to fail: it must exit 1 (only in console
  blocks, where output and commands are told apart by the prompt).
- plain ```` ``` ````, ```` ```bash ```` and ```` ```shell ```` blocks: every line starting
  with a program the pages use (``mrscore``, ``pip``, ``python``, ``apt-get``, ``dask``,
  ``taskset``, ``rosbag``, ``ros2``) is a command; other lines (file trees, error messages,
  comments) are not.
- ```` ```python ```` blocks: executed, in one namespace per page.

A command line holding several commands joined by ``&&`` gives one step per command.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

#: Programs whose lines are commands in a plain (non-console) block.
PROGRAMS = ("mrscore", "pip", "python", "apt-get", "dask", "taskset", "rosbag", "ros2")
_FENCE = re.compile(r"^```(\S*)\s*$")
_PLAIN = ("", "bash", "shell", "sh")


@dataclass(frozen=True)
class Step:
    """One command or one Python block of a page, at its first line (1-based)."""

    page: str
    line: int
    kind: Literal["command", "python"]
    text: str
    expect_error: bool = False

    def where(self) -> str:
        return f"{self.page}:{self.line}"


def fenced_blocks(text: str) -> list[tuple[str, int, list[str]]]:
    """(info string, line of the first content line, content lines) of every fenced block."""
    out: list[tuple[str, int, list[str]]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        info, start = m.group(1), i + 2
        i += 1
        body: list[str] = []
        while i < len(lines) and lines[i].rstrip() != "```":
            body.append(lines[i])
            i += 1
        out.append((info, start, body))
        i += 1
    return out


def _joined(body: list[str], first: int) -> list[tuple[int, str]]:
    """Logical lines (continuations joined) with their first line's number."""
    out: list[tuple[int, str]] = []
    k = 0
    while k < len(body):
        line, number = body[k], first + k
        while line.endswith("\\") and k + 1 < len(body):
            k += 1
            line = line[:-1].rstrip() + " " + body[k].strip()
        out.append((number, line))
        k += 1
    return out


def _is_command(line: str) -> bool:
    word = line.split(" ", 1)[0]
    return word in PROGRAMS and line != word


def page_steps(page: str, text: str) -> list[Step]:
    """The steps of one page, in page order (see the module docstring)."""
    steps: list[Step] = []
    for info, first, body in fenced_blocks(text):
        if info == "python":
            steps.append(Step(page, first, "python", "\n".join(body) + "\n"))
            continue
        if info not in ("console", *_PLAIN):
            continue
        logical = _joined(body, first)
        for n, (number, line) in enumerate(logical):
            if info == "console":
                if not line.startswith("$ "):
                    continue
                command = line[2:].strip()
            elif _is_command(line.strip()):
                command = line.strip()
            else:
                continue
            output = []
            for _, later in logical[n + 1 :]:
                if later.startswith("$ ") or (info != "console" and _is_command(later)):
                    break
                output.append(later)
            fails = info == "console" and bool(output) and output[0].startswith("mrscore: error:")
            for part in split_and(command):
                steps.append(Step(page, number, "command", part, expect_error=fails))
    return steps


def split_and(command: str) -> list[str]:
    """``a && b`` as ``[a, b]`` (outside quotes)."""
    parts, current, quote = [], "", ""
    i = 0
    while i < len(command):
        c = command[i]
        if quote:
            quote = "" if c == quote else quote
        elif c in "'\"":
            quote = c
        elif command.startswith("&&", i):
            parts.append(current.strip())
            current, i = "", i + 2
            continue
        current += c
        i += 1
    parts.append(current.strip())
    return [p for p in parts if p]


def read_steps(path: Path, page: str) -> list[Step]:
    return page_steps(page, path.read_text(encoding="utf-8"))
