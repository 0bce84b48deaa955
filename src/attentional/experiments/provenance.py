"""What made a results folder: ``provenance.json``, and how to read it back.

Every results folder (``simulate``'s, each experiment's, a sweep's) holds a
``provenance.json``: the kind of run, the package version, the command that
runs it again (without the options that change no result: workers, backend),
the ``--set`` overrides, the resolved configuration, the SHA-256 of each layout
and of the goals tree used, and a checksum of each set of value maps
(:func:`~attentional.experiments.sweep.tasks.checksum`: the arrays themselves,
not the file bytes). It is written when the run starts, so that an unfinished
folder says what it is, and again with everything when it ends.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from attentional.errors import InputError
from attentional.io import write_json_atomic

PROVENANCE = "provenance.json"
"""The provenance file's name inside a results folder."""

FORMAT = 1


@dataclass(frozen=True)
class Invocation:
    """How a run was asked for on the command line.

    Attributes:
        command: The command that runs it again (``["attentional", "sweep", ...]``).
        overrides: Its ``--set`` overrides, as given.
    """

    command: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()


@dataclass
class Provenance:
    """The contents of ``provenance.json``.

    Attributes:
        kind: The kind of run (``"sweep"``, ``"fig3"``, ``"simulate"``, ...).
        config: The resolved configuration (JSON data).
        invocation: The command line.
        layouts: SHA-256 of each layout used, by its name or file.
        goals: SHA-256 of each goals tree used, by its file (``"shipped"``: the default).
        value_maps: Checksum of each set of value maps, by name.
        extra: What else the kind of run records (a sweep's grid).
    """

    kind: str
    config: dict[str, Any]
    invocation: Invocation = field(default_factory=Invocation)
    layouts: dict[str, str] = field(default_factory=dict)
    goals: dict[str, str] = field(default_factory=dict)
    value_maps: dict[str, str] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """The file's contents."""
        from attentional import __version__

        return {
            "format": FORMAT,
            "kind": self.kind,
            "version": __version__,
            "command": list(self.invocation.command),
            "overrides": list(self.invocation.overrides),
            "config": self.config,
            **self.extra,
            "layouts": dict(sorted(self.layouts.items())),
            "goals": dict(sorted(self.goals.items())),
            "value_maps": dict(sorted(self.value_maps.items())),
        }


def inputs_of(
    layout_refs: Iterable[str], goals_refs: Iterable[str | None]
) -> tuple[dict[str, str], dict[str, str]]:
    """SHA-256 of each layout (its grid) and goals tree (its checked contents) named."""
    from attentional.experiments.simulation import _layout, _tree

    layouts = {ref: _layout(ref).content_hash() for ref in layout_refs}
    goals = {
        ref or "shipped": hashlib.sha256(_tree(ref).model_dump_json().encode("utf-8")).hexdigest()
        for ref in goals_refs
    }
    return layouts, goals


def write_provenance(out: Path, provenance: Provenance) -> None:
    """Write ``OUT/provenance.json`` atomically."""
    write_json_atomic(out / PROVENANCE, provenance.as_json())


def record_provenance(
    folder: Any,
    kind: str,
    config: Any,
    invocation: Invocation | None = None,
    value_maps: dict[str, Any] | None = None,
    layout: Any = None,
    goals: str | None = None,
) -> None:
    """One call for a command's folder: write its ``provenance.json`` through the folder.

    Args:
        folder: The :class:`~attentional.experiments.folder.ResultsFolder` it holds.
        kind: The kind of run.
        config: Its :class:`~attentional.experiments.config.ExperimentConfig`.
        invocation: The command line.
        value_maps: The value maps used: ``{name: ValueMap or array}``, checksummed.
        layout: The :class:`~attentional.world.layout.Layout` used (default: the config's).
        goals: The goals tree file used (default: the config's).
    """
    from attentional.experiments.sweep.tasks import checksum

    if layout is not None:
        layouts = {layout.name: layout.content_hash()}
        _, tree = inputs_of((), (goals,))
    else:
        layouts, tree = inputs_of((config.experiment.layout,), (config.experiment.goals,))
    sums = {}
    if value_maps:
        arrays = {name: getattr(value, "q", value) for name, value in value_maps.items()}
        sums["value_maps"] = checksum(arrays)
    record = Provenance(
        kind,
        config.model_dump(mode="json", exclude_none=True),
        invocation or Invocation(),
        layouts,
        tree,
        sums,
    )
    with folder.writing([PROVENANCE]):
        write_provenance(folder.path, record)


def read_provenance(out: Path) -> dict[str, Any] | None:
    """A folder's ``provenance.json`` (None if it has none).

    Raises:
        InputError: If it is there but not a provenance file.
    """
    path = out / PROVENANCE
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as error:
        raise InputError(path, f"not a provenance file ({error})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(path, "not a provenance file of this version")
    return data
