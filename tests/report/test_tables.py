"""Table export to CSV, Markdown and LaTeX."""

from __future__ import annotations

import csv
import io

from mrscore.report.tables import (
    columns_of,
    format_value,
    latex_escape,
    to_csv,
    to_latex,
    to_markdown,
)

ROWS = [
    {"algorithm": "greedy", "fleet_size": 3, "median": 123.456789, "ok": True},
    {"algorithm": "a|b_c & 50%", "fleet_size": 11, "median": None, "ok": False},
]


def test_columns_keep_first_row_order_and_add_later_keys() -> None:
    rows = [{"b": 1, "a": 2}, {"a": 3, "c": 4}]
    assert columns_of(rows) == ["b", "a", "c"]


def test_csv_round_trips_full_precision() -> None:
    text = to_csv(ROWS)
    parsed = list(csv.reader(io.StringIO(text)))
    assert parsed[0] == ["algorithm", "fleet_size", "median", "ok"]
    assert parsed[1] == ["greedy", "3", "123.456789", "true"]
    assert parsed[2] == ["a|b_c & 50%", "11", "", "false"]
    assert float(parsed[1][2]) == 123.456789
    assert text.endswith("\r\n")


def test_csv_neutralises_formula_text_but_not_numbers() -> None:
    text = to_csv([{"name": '=HYPERLINK("x")', "value": -1.5, "other": "@sum"}])
    parsed = list(csv.reader(io.StringIO(text)))
    assert parsed[1] == ['\'=HYPERLINK("x")', "-1.5", "'@sum"]


def test_markdown_escapes_pipes_and_aligns_numbers() -> None:
    text = to_markdown(ROWS)
    lines = text.splitlines()
    assert lines[0] == "| algorithm | fleet_size | median | ok |"
    assert lines[1] == "|:---|---:|---:|:---|"
    assert lines[2] == "| greedy | 3 | 123.5 | yes |"
    assert lines[3] == "| a\\|b_c & 50% | 11 |  | no |"


def test_latex_escapes_special_characters() -> None:
    text = to_latex(ROWS, caption="Results_1")
    assert "\\begin{tabular}{lrrl}" in text
    assert "a|b\\_c \\& 50\\%" in text
    assert "\\caption{Results\\_1}" in text
    assert text.count("\\\\") == 3  # header and two rows
    assert latex_escape("\\x{}~^$#") == (
        "\\textbackslash{}x\\{\\}\\textasciitilde{}\\textasciicircum{}\\$\\#"
    )


def test_format_value() -> None:
    assert format_value(None) == ""
    assert format_value(float("nan")) == ""
    assert format_value(0.123456) == "0.1235"
    assert format_value(2000.0) == "2000"
    assert format_value(True) == "yes"
    assert format_value(7) == "7"


def test_empty_table() -> None:
    assert to_csv([]) == "\r\n"
    assert to_markdown([]).startswith("| ")
