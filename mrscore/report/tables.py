"""Table export: the same rows as CSV, Markdown and LaTeX.

A table is a sequence of rows, each a mapping from column name to a value (``str``, ``int``,
``float``, ``bool`` or ``None``). The columns are the keys of the first row, in order, followed
by any key that only later rows carry. A missing or ``None`` value is an empty cell.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence

Row = Mapping[str, object]

#: Characters a spreadsheet would read as the start of a formula; text cells that begin with
#: one are prefixed with an apostrophe so that an opened CSV never evaluates bundle text.
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")

_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def columns_of(rows: Sequence[Row]) -> list[str]:
    """The column names of ``rows``: first-row order, then keys first seen in later rows."""
    seen: dict[str, None] = {}
    for row in rows:
        for key in row:
            seen.setdefault(key, None)
    return list(seen)


def format_value(value: object, digits: int = 4) -> str:
    """A value as a human-readable cell: floats with ``digits`` significant digits, ``None``
    and NaN as an empty string, booleans as ``yes``/``no``."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        return f"{value:.{digits}g}"
    return str(value)


def _csv_cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        # repr keeps every digit, so a CSV round trip loses nothing.
        return "" if math.isnan(value) else repr(value)
    text = str(value)
    if text.startswith(_FORMULA_START):
        return "'" + text
    return text


def to_csv(rows: Sequence[Row]) -> str:
    """The rows as RFC 4180 CSV with a header line (full float precision, ``\\r\\n`` line ends).

    Text cells that start like a spreadsheet formula (``=``, ``+``, ``-``, ``@``) get a leading
    apostrophe so that a CSV made from submitted text cannot run formulas when opened.
    """
    cols = columns_of(rows)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\r\n")
    writer.writerow([_csv_cell(c) for c in cols])
    for row in rows:
        writer.writerow([_csv_cell(row.get(c)) for c in cols])
    return buf.getvalue()


def _md_cell(value: object, digits: int) -> str:
    text = format_value(value, digits)
    # A pipe ends a cell and a newline ends the row in GitHub-flavoured Markdown.
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("\r", " ").replace("\n", " ")


def to_markdown(rows: Sequence[Row], digits: int = 4) -> str:
    """The rows as a GitHub-flavoured Markdown table; numbers are right-aligned.

    Floats are shown with ``digits`` significant digits; ``|`` in text is escaped.
    """
    cols = columns_of(rows)
    numeric = [_is_numeric_column(rows, c) for c in cols]
    header = "| " + " | ".join(_md_cell(c, digits) for c in cols) + " |"
    rule = "|" + "|".join("---:" if n else ":---" for n in numeric) + "|"
    lines = [header, rule]
    for row in rows:
        lines.append("| " + " | ".join(_md_cell(row.get(c), digits) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def latex_escape(text: str) -> str:
    """``text`` with LaTeX's special characters escaped (for use in a tabular cell)."""
    out = "".join(_LATEX_SPECIAL.get(ch, ch) for ch in text)
    return out.replace("\r", " ").replace("\n", " ")


def to_latex(rows: Sequence[Row], digits: int = 4, caption: str | None = None) -> str:
    """The rows as a LaTeX ``tabular`` in booktabs style (needs ``\\usepackage{booktabs}``).

    Numbers are right-aligned, text left-aligned, special characters escaped. With
    ``caption`` the tabular is wrapped in a ``table`` environment.
    """
    cols = columns_of(rows)
    spec = "".join("r" if _is_numeric_column(rows, c) else "l" for c in cols)
    lines = [f"\\begin{{tabular}}{{{spec}}}", "\\toprule"]
    lines.append(" & ".join(latex_escape(c) for c in cols) + r" \\")
    lines.append("\\midrule")
    for row in rows:
        cells = (latex_escape(format_value(row.get(c), digits)) for c in cols)
        lines.append(" & ".join(cells) + r" \\")
    lines.extend(["\\bottomrule", "\\end{tabular}"])
    if caption is not None:
        lines = [
            "\\begin{table}",
            "\\centering",
            f"\\caption{{{latex_escape(caption)}}}",
            *lines,
            "\\end{table}",
        ]
    return "\n".join(lines) + "\n"


def _is_numeric_column(rows: Sequence[Row], column: str) -> bool:
    values = [row.get(column) for row in rows if row.get(column) is not None]
    return bool(values) and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in values
    )
