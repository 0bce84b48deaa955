"""``summary.json``: a typed summary written by one function and read back by one.

The file is the model's fields as indented JSON with sorted keys (``None`` as
``null``, floats as Python writes them, ``NaN`` where a ratio has no steps), the
bytes every run of this project has written. The reader is strict: a field of the
wrong type (``"ratio": "0.5"``), a missing one or one no model knows refuses the
file in one line naming it and the first wrong field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

from attentional.errors import InputError, quoted
from attentional.io import write_json_atomic

SUMMARY_FILE = "summary.json"
"""The summary's name inside a results folder."""


class SummaryModel(BaseModel):
    """The base of every summary model: frozen, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    KIND: ClassVar[str] = "a run"
    """The run whose summary it is, as the messages name it (``fig3``, ``compare``)."""

    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ()
    """Fields not written while empty (None, ``()`` or ``{}``): a summary of one block
    of seeds and no paired rows is the file written before those fields existed."""

    def document(self) -> dict[str, Any]:
        """The summary as the JSON document it is written as (floats kept, ``NaN`` too)."""
        document = self.model_dump()
        for name in self.LEFT_OUT_EMPTY:
            if document.get(name) in (None, (), [], {}):
                document.pop(name, None)
        return document


SummaryT = TypeVar("SummaryT", bound=SummaryModel)


def write_summary(path: str | Path, summary: SummaryModel) -> None:
    """Write ``summary`` to ``path`` atomically: indented JSON, keys sorted, one final newline.

    Raises:
        InputError: If the file cannot be written (one line naming it).
    """
    write_json_atomic(path, summary.document())


def read_summary(path: str | Path, model: type[SummaryT]) -> SummaryT:
    """The summary in ``path``, checked against ``model`` (strictly: no value converted).

    Raises:
        InputError: If the file cannot be read, is not JSON, or a field is missing,
            unknown or of the wrong type: one line naming the file and the first
            wrong field (``fig3[0].ratio``).
    """
    path = Path(path)
    try:
        text = path.read_bytes()
    except OSError as error:
        raise InputError(path, f"cannot read it: {error.strerror or error}") from None
    try:
        return model.model_validate_json(text, strict=True)
    except ValidationError as error:
        first = error.errors(include_url=False)[0]
        what = f"not a summary of {model.KIND}"
        why = first["msg"][:1].lower() + first["msg"][1:]
        where = field_path(first["loc"])
        if first["type"] == "json_invalid" or not where:
            raise InputError(path, f"{what}: {why}") from None
        given = "" if first["type"] == "missing" else f" (found {quoted(first['input'])})"
        raise InputError(path, f"{what}: {where}: {why}{given}") from None


def field_path(loc: tuple[int | str, ...]) -> str:
    """A validation error's location as a path: ``("fig3", 0, "ratio")`` -> ``fig3[0].ratio``."""
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else part
    return text
