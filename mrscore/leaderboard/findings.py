"""What a check found: the problems of a bundle, collected while the check goes on (a check
reports every problem instead of stopping at the first)."""

from __future__ import annotations

import os
from pathlib import Path

from mrscore.spec.bundle import CheckProblem


class Findings:
    """The problems found in bundle ``bundle`` so far, in the order they were found."""

    def __init__(self, bundle: Path) -> None:
        self.bundle = bundle
        self.items: list[CheckProblem] = []

    def add(self, code: str, file: str, message: str) -> None:
        """Record one problem: its stable ``code``, the bundle ``file`` it is about and the
        one-line ``message``."""
        self.items.append(CheckProblem(code=code, file=file, message=message))

    def add_error(self, code: str, file: str, exc: BaseException, root: Path) -> None:
        """Record an error raised on a file of the bundle extracted at ``root``, its paths
        named from the bundle's root (the temporary folder means nothing to the reader)."""
        self.add(code, file, str(exc).replace(str(root) + os.sep, ""))
