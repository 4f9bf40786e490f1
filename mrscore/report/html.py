"""HTML rendering shared by reports and the leaderboard site: the jinja2 environment (autoescape
always on), the views of figures and exportable tables, and the page's
Content-Security-Policy.

Pages are self-contained: CSS and the one small script are inline, figures are ``data:`` URIs,
nothing is fetched from the network. The policy allows only the page's own script (by its
SHA-256), so text that reached a page unescaped still could not run.
"""

from __future__ import annotations

import base64
import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import jinja2
from markupsafe import Markup

from mrscore.report.tables import Row, columns_of, format_value, to_csv, to_latex, to_markdown

_TEMPLATES = "mrscore.report"


@dataclass(frozen=True)
class FigureView:
    """A figure ready for a page: anchor key, ``data:`` URI, alt text and caption."""

    key: str
    uri: str
    alt: str
    caption: str


@dataclass(frozen=True)
class ExportTable:
    """A table shown in a page with CSV download and Markdown/LaTeX copy blocks.

    Attributes:
        key: HTML id and CSV file stem (letters, digits, ``-``, ``_``).
        title: heading shown above the table.
        columns: column names in order.
        rows: the values, one mapping per row.
        cells: the display text of each cell (rows × columns).
        csv_uri: the CSV as a ``data:text/csv`` URI.
        markdown: the Markdown export.
        latex: the LaTeX export.
        sortable: whether column headers sort the table.
        links: optional per-row link targets (relative URLs) for the first column.
    """

    key: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[Row, ...]
    cells: tuple[tuple[str, ...], ...]
    csv_uri: str
    markdown: str
    latex: str
    sortable: bool = True
    links: tuple[str | None, ...] = ()


def export_table(
    key: str,
    title: str,
    rows: Sequence[Row],
    *,
    sortable: bool = True,
    links: Sequence[str | None] = (),
) -> ExportTable:
    """Build an :class:`ExportTable` from ``rows`` (see :mod:`mrscore.report.tables`)."""
    cols = tuple(columns_of(rows))
    csv_text = to_csv(rows)
    return ExportTable(
        key=key,
        title=title,
        columns=cols,
        rows=tuple(rows),
        cells=tuple(tuple(format_value(r.get(c)) for c in cols) for r in rows),
        csv_uri="data:text/csv;charset=utf-8;base64,"
        + base64.b64encode(csv_text.encode("utf-8")).decode("ascii"),
        markdown=to_markdown(rows),
        latex=to_latex(rows, caption=title),
        sortable=sortable,
        links=tuple(links),
    )


@cache
def environment() -> jinja2.Environment:
    """The jinja2 environment of every page: package templates, autoescape on for all of them
    (including templates without an .html suffix), undefined names are errors."""
    env = jinja2.Environment(
        loader=jinja2.PackageLoader(_TEMPLATES, "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.globals["fmt"] = format_value
    return env


@cache
def page_script() -> str:
    """The inline script of every page (error capture, copy buttons, sortable tables)."""
    loader = environment().loader
    assert loader is not None
    source, _, _ = loader.get_source(environment(), "page.js")
    return source


def content_security_policy() -> str:
    """The page's policy: no network at all, images only from ``data:``, inline styles, and
    only the page's own script (allowed by its SHA-256)."""
    digest = base64.b64encode(hashlib.sha256(page_script().encode("utf-8")).digest()).decode()
    return (
        "default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
        f"script-src 'sha256-{digest}'; base-uri 'none'; form-action 'none'"
    )


def render_page(template: str, context: Mapping[str, Any]) -> str:
    """Render ``template`` with ``context`` plus the page script and its policy."""
    tmpl = environment().get_template(template)
    return tmpl.render(
        **context,
        # The page's own script, not data: it must reach the page verbatim for its hash.
        page_script=Markup(page_script()),
        csp=content_security_policy(),
    )
