"""Reading the project's input files: text and TOML, with one-line errors that say where.

Every reader of a user's file (layouts, scenarios, goals trees, configs,
value-map sidecars) goes through here, so that a missing file, an unreadable
one, bad TOML and a field its model refuses give the same kind of message:
``FILE: no such ... file``, ``FILE: cannot read ...``, ``FILE:LINE:COL:
invalid TOML: ...``, ``FILE:LINE:COL: section.key: what is wrong``
(:func:`validation_error`).
"""

from __future__ import annotations

import codecs
import errno
import json
import math
import os
import re
import stat
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, get_args

from pydantic import BaseModel, ValidationError

from attentional.errors import InputError, close_match, quoted
from attentional.npz import MAX_NPZ_ARRAY_BYTES, NPZ_ERRORS, read_npz

__all__ = ["MAX_NPZ_ARRAY_BYTES", "NPZ_ERRORS", "read_npz"]

MAX_INPUT_BYTES = 8 * 1024 * 1024
"""The largest input file read (8 MiB; a 200x200 layout is 40 KB): larger ones are refused."""

MAX_JSON_BYTES = 1 << 20
"""The largest sidecar read, bytes (they are about 1 KB)."""


def read_json(path: str | Path, what: str, max_bytes: int = MAX_JSON_BYTES) -> Any:
    """A small JSON file of the project, every failure one :class:`InputError`.

    Refuses what is not a regular file, more than ``max_bytes``, not UTF-8,
    not JSON, nested too deeply, or holding ``NaN`` or ``Infinity``.

    Raises:
        FileNotFoundError: If it does not exist (the caller says what is missing).
        InputError: For anything else.
    """
    path = Path(path)
    try:
        # Looked at before it is opened: opening a pipe would wait for a writer.
        if not stat.S_ISREG(path.stat().st_mode):
            raise InputError(path, f"the {what} is not a regular file")
        with path.open("rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise InputError(path, f"the {what} is not a regular file")
            raw = handle.read(max_bytes + 1)
    except FileNotFoundError:
        raise
    except OSError as error:
        raise InputError(path, f"cannot read the {what}: {error.strerror or error}") from None
    return parse_json(raw, path, what, max_bytes)


def parse_json(raw: bytes, path: str | Path, what: str, max_bytes: int = MAX_JSON_BYTES) -> Any:
    """:func:`read_json` of a file's bytes already read (``path`` names it in errors).

    Raises:
        InputError: For more than ``max_bytes``, not UTF-8, not JSON, too deep, or a constant.
    """
    if len(raw) > max_bytes:
        raise InputError(path, f"the {what} is larger than {max_bytes} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InputError(path, f"the {what} is not UTF-8 text (byte {error.start})") from None
    try:
        return json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as error:
        raise InputError(path, f"not valid JSON: {error.msg}", error.lineno, error.colno) from None
    except RecursionError:
        raise InputError(path, f"the {what} is nested too deeply") from None
    except ValueError as error:  # NaN or Infinity
        raise InputError(path, str(error)) from None


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows (refused)")


def read_text(
    path: str | Path, what: str, missing: str | None = None, max_bytes: int = MAX_INPUT_BYTES
) -> str:
    """The UTF-8 text of a user's file (a UTF-8 byte-order mark at its start is skipped).

    Args:
        path: The file.
        what: What it is, for messages (``"scenario"``, ``"goals tree"``, ...).
        missing: The message when it does not exist (``"no such {what} file"`` by default).
        max_bytes: The largest file read; a larger one is refused after reading this much.

    Raises:
        InputError: If it is missing, not a regular file (a folder, a device, a pipe),
            a loop of symbolic links, unreadable, larger than ``max_bytes`` or not UTF-8.
    """
    text, is_complete = read_text_prefix(path, what, missing, max_bytes)
    if not is_complete:
        raise InputError(printable_path(path), f"the {what} file is larger than {max_bytes} bytes")
    return text


def read_text_prefix(
    path: str | Path, what: str, missing: str | None = None, max_bytes: int = MAX_INPUT_BYTES
) -> tuple[str, bool]:
    """At most ``max_bytes`` of a user's file as text, and whether that was all of it.

    The checks of :func:`read_text`, which it serves; when the file is longer, the text
    ends at the last whole line read (so that a reader can still name a fault in it).

    Raises:
        InputError: As :func:`read_text` does, except for the size.
    """
    source = printable_path(path)
    data = _read_at_most(path, what, missing, max_bytes + 1)
    is_complete = len(data) <= max_bytes
    if not is_complete:
        data = data[: data.rfind(b"\n", 0, max_bytes) + 1]
    data = data.removeprefix(codecs.BOM_UTF8)
    try:
        return data.decode("utf-8"), is_complete
    except UnicodeDecodeError as error:
        raise InputError(
            source,
            f"cannot read the {what}: not UTF-8 text (byte 0x{data[error.start]:02x}"
            f" at offset {error.start})",
        ) from None


def read_bytes(
    path: str | Path, what: str, missing: str | None = None, max_bytes: int = MAX_INPUT_BYTES
) -> bytes:
    """The bytes of a user's file, with the checks of :func:`read_text` but for UTF-8.

    Raises:
        InputError: If it is missing, not a regular file, a loop of symbolic links,
            unreadable or larger than ``max_bytes``.
    """
    data = _read_at_most(path, what, missing, max_bytes + 1)
    if len(data) > max_bytes:
        raise InputError(printable_path(path), f"the {what} file is larger than {max_bytes} bytes")
    return data


def _read_at_most(path: str | Path, what: str, missing: str | None, limit: int) -> bytes:
    """At most ``limit`` bytes of a regular file, every failure one :class:`InputError`."""
    name = str(path)
    source = printable_path(path)
    if "\0" in name:
        raise InputError(source, f"the {what} file's path holds a NUL byte")
    try:
        # Looked at before it is opened: opening a pipe would wait for a writer.
        status = os.stat(name)
        if not stat.S_ISREG(status.st_mode):
            kind = "a folder, " if stat.S_ISDIR(status.st_mode) else ""
            raise InputError(source, f"cannot read the {what}: {kind}not a regular file")
        with open(name, "rb") as handle:
            return handle.read(limit)
    except FileNotFoundError:
        broken = " (a symbolic link to a missing file)" if os.path.islink(name) else ""
        raise InputError(source, (missing or f"no such {what} file") + broken) from None
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise InputError(source, f"cannot read the {what}: a symbolic link loop") from None
        raise InputError(source, f"cannot read the {what}: {error.strerror or error}") from None


def printable_path(path: str | Path) -> str:
    """A path as messages show it: control characters (a NUL, a newline) escaped."""
    text = str(path)
    if text.isprintable():
        return text
    return "".join(char if char.isprintable() else repr(char)[1:-1] for char in text)


_TOML_POSITION = re.compile(r"^(?P<message>.*) \(at line (?P<line>\d+), column (?P<col>\d+)\)$")
_TOML_END = " (at end of document)"


def load_toml(text: str, source: str | Path) -> dict[str, Any]:
    """Parse TOML text.

    Raises:
        InputError: ``FILE:LINE:COL: invalid TOML: what`` (the position where tomllib gives one).
    """
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise InputError(source, "invalid TOML: arrays or tables nested too deeply") from None
    except tomllib.TOMLDecodeError as error:
        message, line, col = _toml_error_position(str(error), text)
        raise InputError(source, f"invalid TOML: {message}", line, col) from None


def _toml_error_position(error: str, text: str) -> tuple[str, int | None, int | None]:
    """Split tomllib's ``... (at line L, column C)`` into the message and its position."""
    match = _TOML_POSITION.match(error)
    if match:
        return match["message"], int(match["line"]), int(match["col"])
    if error.endswith(_TOML_END):
        return error[: -len(_TOML_END)], text.count("\n") + 1, len(text) - text.rfind("\n")
    return error, None, None


_FIELD_PATH = re.compile(r"[A-Za-z_]\w*(\.\w+)*")


_QUOTED = re.compile(r"'([^']*)'")
"""A choice as pydantic quotes it in ``ctx``: ``'sequence', 'selector' or 'leaf'``."""


def fault_message(fault: Any) -> str:
    """What a pydantic fault (an item of ``errors()``) says, in this project's words.

    A validator's message without pydantic's "Value error, "; a key the model does not
    have is an "unknown field" (pydantic: "Extra inputs are not permitted"; the
    closest field is :func:`field_hint`'s, which knows the model); a mistyped
    choice (a literal, a tagged union's tag) says the closest choice.
    """
    kind, context = fault["type"], fault.get("ctx") or {}
    if kind == "extra_forbidden":
        return "unknown field"
    message = str(fault["msg"]).removeprefix("Value error, ")
    if kind == "literal_error" and isinstance(fault.get("input"), str):
        return message + _choice_hint(fault["input"], context.get("expected", ""))
    if kind == "union_tag_invalid":
        return message + _choice_hint(str(context.get("tag", "")), context.get("expected_tags", ""))
    return message


def _choice_hint(word: str, quoted_choices: str) -> str:
    """`` (did you mean 'leaf'?)`` for ``word`` among pydantic's quoted choices; "" if none."""
    match = close_match(word, _QUOTED.findall(quoted_choices))
    return f" (did you mean {match!r}?)" if match is not None else ""


def field_hint(model: Any, loc: Sequence[str | int], prefix: Sequence[str | int] = ()) -> str:
    """`` (did you mean goal.0.label?)`` for an unknown field at ``loc`` of ``model``.

    ``loc`` is walked through the models' fields: a list's items, and a tagged
    union's member named by its tag (pydantic puts the tag in ``loc``; the hint
    leaves it out), or every member when the tag is not there. "" when the place
    is not a model's or no field is close. ``prefix``: where the model's data
    stands in the document (named in the hint).
    """
    models = _models_in(model)
    shown: list[str | int] = [*prefix]
    for part in loc[:-1]:
        if isinstance(part, int):  # an item of a list: the same models
            shown.append(part)
            continue
        fields = [m.model_fields[part] for m in models if part in m.model_fields]
        if fields:
            models = [inner for field in fields for inner in _models_in(field.annotation)]
            shown.append(part)
        else:  # a union's tag: its member
            models = [m for m in models if _has_tag(m, part)]
    names = sorted({name for m in models for name in m.model_fields})
    match = close_match(str(loc[-1]), names) if loc else None
    if match is None:
        return ""
    return f" (did you mean {'.'.join(str(part) for part in (*shown, match))}?)"


def _has_tag(model: Any, tag: str) -> bool:
    """Whether one of ``model``'s fields is the literal ``tag`` (a tagged union's member)."""
    return any(tag in get_args(field.annotation) for field in model.model_fields.values())


def _models_in(annotation: Any) -> list[Any]:
    """The pydantic models an annotation names: itself, or in ``list[...]``, ``X | None``..."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [model for arg in get_args(annotation) for model in _models_in(arg)]


def validation_error(
    error: ValidationError,
    source: str | Path,
    text: str = "",
    prefix: tuple[str | int, ...] = (),
    overrides: Sequence[str] = (),
    model: Any = None,
) -> InputError:
    """The first fault of a pydantic validation as one line: ``FILE:LINE:COL: where: what``.

    A check of the whole model (``loc`` empty) names the field it is about at
    the start of its message, ``"goal.2.parent: ..."``; that path is then the
    fault's place.

    Args:
        error: What pydantic raised.
        source: The file (or flag) the data came from.
        text: The file's TOML text, to find the line and column of the bad key ("" when
            there is none: JSON, defaults).
        prefix: Where the validated data stands in the document, e.g. ``("world",)`` for
            the ``[world]`` table validated alone.
        overrides: ``section.key=value`` strings applied over the file: a fault in a field
            that one of them set is reported as that override, not as the file.
        model: The model validated, to name the field closest to an unknown one.
    """
    first = error.errors()[0]
    loc: tuple[str | int, ...] = (*prefix, *first["loc"])
    message = fault_message(first)
    if first["type"] == "extra_forbidden" and model is not None:
        message += field_hint(model, first["loc"], prefix)
    named, found, rest = message.partition(": ")
    if not first["loc"] and found and _FIELD_PATH.fullmatch(named):
        loc = (*prefix, *(int(part) if part.isdigit() else part for part in named.split(".")))
        message = rest
    where = ".".join(str(part) for part in loc)
    line_message = f"{where}: {message}" if where else message
    field = ".".join(str(part) for part in loc[:2])
    for override in overrides:
        if override.split("=", 1)[0].strip() == field:
            return InputError(f"--set {override}", line_message)
    line, col = None, None
    # The bad key's place; for an item of an inline array (``snapshots.0``), its key's.
    for end in range(len(loc), 0, -1):
        if not text or line is not None:
            break
        line, col = locate_toml_key(text, loc[:end])
    return InputError(source, line_message, line, col)


_HEADER = re.compile(r"^\s*\[\[?\s*([A-Za-z0-9_.\-]+)\s*\]\]?")


def locate_toml_key(text: str, loc: tuple[Any, ...]) -> tuple[int | None, int | None]:
    """Best-effort 1-based ``(line, column)`` of a key path in a TOML document.

    Handles what our files use: top-level keys, ``[table]`` keys, ``[[array]]``
    entries by index, arrays of tables inside them (``[[moving.changes]]``, counted
    per entry), and the elements of an inline array of pairs (``cells = [[1, 2],
    [1, 3]]``) by index. Returns the position of the value after ``key =``; the
    table header when the key is absent; ``(None, None)`` when nothing matches.
    """
    lines = text.splitlines()
    parts = tuple(part for part in loc if isinstance(part, str | int))
    headers = _table_headers(lines)
    known = {table for _, table in headers}
    # The table: the longest start of ``loc`` that is a table of the document.
    size = next((n for n in range(len(parts), 0, -1) if parts[:n] in known), 0)
    want_table, key, rest = (
        parts[:size],
        (parts[size] if size < len(parts) else None),
        parts[size + 1 :],
    )
    header_line = next((number for number, table in headers if table == want_table), None)
    if key is None:
        return header_line, (1 if header_line else None)
    starts = {number for number, _ in headers}
    table: tuple[Any, ...] = ()
    tables = dict(headers)
    for number, line in enumerate(lines, start=1):
        if number in starts:
            table = tables[number]
            continue
        if table != want_table:
            continue
        match = re.match(rf"^\s*{re.escape(str(key))}\s*=\s*", line)
        if match:
            col = match.end() + 1
            if rest and isinstance(rest[0], int):
                col = _nth_pair_column(line, match.end(), rest[0]) or col
            return number, col
    # A key that is really an array of tables (``[[moving.changes]]``): its first header.
    first_entry = next((number for number, t in headers if t == (*want_table, key, 0)), None)
    if first_entry is not None:
        return first_entry, 1
    return header_line, (1 if header_line else None)


def _table_headers(lines: list[str]) -> list[tuple[int, tuple[Any, ...]]]:
    """Every table header as ``(line, key path)``.

    ``[a]`` is ``("a",)``, the third ``[[a]]`` is ``("a", 2)``, and the ``i``-th
    ``[[a.b]]`` under it is ``("a", 2, "b", i)``.
    """
    latest: dict[tuple[Any, ...], int] = {}  # the index of the last entry of each array
    headers = []
    for number, line in enumerate(lines, start=1):
        header = _HEADER.match(line)
        if not header:
            continue
        is_array = line.lstrip().startswith("[[")
        names = header.group(1).split(".")
        path: tuple[Any, ...] = ()
        for position, name in enumerate(names):
            path = (*path, name)
            if position == len(names) - 1 and is_array:
                latest[path] = latest.get(path, -1) + 1
                path = (*path, latest[path])
            elif path in latest:
                path = (*path, latest[path])
        headers.append((number, path))
    return headers


def _nth_pair_column(line: str, start: int, index: int) -> int | None:
    depth, seen = 0, -1
    for position in range(start, len(line)):
        char = line[position]
        if char == "[":
            depth += 1
            if depth == 2:
                seen += 1
                if seen == index:
                    return position + 1
        elif char == "]":
            depth -= 1
    return None


def distinct(values: tuple[Any, ...]) -> tuple[Any, ...]:
    """A pydantic check of a list that is a set: each value once (``AfterValidator(distinct)``).

    Raises:
        ValueError: Naming the first value listed twice.
    """
    seen: list[Any] = []
    for value in values:
        if value in seen:
            raise ValueError(f"{quoted(value)} is listed twice (each value once)")
        seen.append(value)
    return values


class NotFinite(ValueError):
    """A NaN or an infinity where a number is read; ``loc`` is its key path."""

    def __init__(self, loc: tuple[str | int, ...]) -> None:
        super().__init__(".".join(str(part) for part in loc))
        self.loc = loc


def for_strict_validation(data: Any, loc: tuple[str | int, ...] = ()) -> Any:
    """TOML data made ready for pydantic's strict mode, and every number checked finite.

    Arrays become tuples (strict mode takes a tuple field only from a tuple);
    nothing else is converted, so ``"2"`` stays a string and ``true`` a boolean, and
    strict validation refuses them where numbers are expected.

    Raises:
        NotFinite: At the first NaN or infinity (TOML writes them ``nan``, ``inf``).
    """
    if isinstance(data, float) and not math.isfinite(data):
        raise NotFinite(loc)
    if isinstance(data, dict):
        return {key: for_strict_validation(value, (*loc, key)) for key, value in data.items()}
    if isinstance(data, list | tuple):
        return tuple(for_strict_validation(value, (*loc, i)) for i, value in enumerate(data))
    return data
