"""What the doc test reads out of a page: commands, their expected failure, Python blocks."""

from __future__ import annotations

from doc_blocks import page_steps, split_and

PAGE = """\
# A page

```console
$ mrscore validate docs/examples   # a comment
5 files, 0 errors, 0 warnings
$ mrscore score --setup s \\
    --map m.yaml
mrscore: error: m.yaml: missing
```

```
pip install -e . && mrscore run x --runs 2
mrscore: error: not a command, an output line
site/index.html                 a file tree
```

```yaml
kind: setup
```

```python
print("hello")
```
"""


def test_steps_in_page_order_with_lines_and_expected_failures() -> None:
    steps = page_steps("p.md", PAGE)
    # counted by hand from PAGE above
    assert [(s.line, s.kind, s.text, s.expect_error) for s in steps] == [
        (4, "command", "mrscore validate docs/examples   # a comment", False),
        (6, "command", "mrscore score --setup s --map m.yaml", True),
        (12, "command", "pip install -e .", False),
        (12, "command", "mrscore run x --runs 2", False),
        (22, "python", 'print("hello")\n', False),
    ]


def test_split_and_keeps_quoted_ampersands() -> None:
    assert split_and('a "x && y" && b') == ['a "x && y"', "b"]
