"""The typer application that every CLI module registers its verbs on."""

from __future__ import annotations

from typing import Any, get_args, get_origin

import typer
import typer.core

app = typer.Typer(
    name="mrscore",
    help=(
        "Benchmark multi-robot exploration: validate setups, run the reference simulator, "
        "score foreign logs, report and publish results."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _root() -> None:
    # A callback keeps ``mrscore`` a group of verbs even when only the one verb asked for is
    # registered (typer would otherwise run a lone command without its name).
    pass


_NAMES = {int: "INTEGER", float: "FLOAT", str: "TEXT", bool: "BOOLEAN"}


def _annotation_label(annotation: Any) -> str:
    origin = get_origin(annotation)
    if origin is list:
        return _annotation_label(get_args(annotation)[0])
    if origin is tuple:
        return " ".join(_annotation_label(item) for item in get_args(annotation))
    if annotation in _NAMES:
        return _NAMES[annotation]
    return getattr(annotation, "__name__", str(annotation)).upper()


def value_label(param: Any) -> str | None:
    """The value column of a typer parameter's help: its metavar if it has one, nothing for a
    flag or a counter (they take no value), the choices as ``[a|b]``, else the value's kind
    in capitals (INTEGER, FLOAT, TEXT, PATH, FILE, DATETIME; a list's items' kind)."""
    is_option = isinstance(param, typer.core.TyperOption)
    if is_option and param.metavar is not None:
        return str(param.metavar)
    if is_option and (param.is_flag or param.count):
        return None
    desc = param.type_descriptor
    if desc.is_choice:
        return "[" + "|".join(str(c) for c in desc.choices or ()) + "]"
    if desc.is_file:
        return "FILE"
    if desc.is_path:
        return str(desc.path_type).upper()
    if desc.is_datetime:
        return "DATETIME"
    return _annotation_label(desc.annotation)


def _display_type_rich(self: Any, ctx: Any) -> str | None:
    del ctx
    return value_label(self)


# Typer labels every value by its Python annotation in angle brackets, a flag included
# (``--json <bool>``), which reads as if the flag took a value; the help names the kind of
# value instead (INTEGER, PATH, ...) and shows nothing after a flag.
typer.core.TyperOption.display_type_rich = _display_type_rich  # type: ignore[method-assign]
typer.core.TyperArgument.display_type_rich = _display_type_rich  # type: ignore[method-assign]
