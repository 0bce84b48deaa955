"""What made a results folder: ``provenance.json``, and how to read it back.

Every results folder (``simulate``'s, each experiment's, a sweep's) holds a
``provenance.json``: the kind of run, the package version, the command that
runs it again (without the options that change no result: workers, backend),
the ``--set`` overrides, the resolved configuration, the SHA-256 of each layout
and of the goals tree used, and a checksum of each set of value maps
(:func:`~attentional.engine.tasks.checksum`: the arrays themselves,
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

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from attentional.errors import InputError
from attentional.inputs import read_json, validation_error
from attentional.io import write_json_atomic
from attentional.viz.tables import plural

PROVENANCE = "provenance.json"
"""The provenance file's name inside a results folder."""

FORMAT = 1
MAX_PROVENANCE_BYTES = 16 << 20
"""The largest ``provenance.json`` read (a sweep's is a few KB)."""


class ProvenanceFile(BaseModel):
    """``provenance.json`` as it is written and read back (strictly: no value converted)."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)

    format: int = Field(ge=FORMAT, le=FORMAT, description="The file's format (1).")
    kind: str = Field(max_length=100, description="The kind of run.")
    version: str = Field(max_length=100, description="The package version that wrote it.")
    command: list[str] = Field(description="The command that runs it again.")
    overrides: list[str] = Field(description="Its ``--set`` overrides.")
    config: dict[str, dict[str, Any]] = Field(description="The resolved configuration.")
    layouts: dict[str, str] = Field(description="SHA-256 of each layout, by name or file.")
    goals: dict[str, str] = Field(description="SHA-256 of each goals tree.")
    value_maps: dict[str, str] = Field(description="Checksum of each set of value maps.")
    sweep: dict[str, list[Any]] | None = Field(None, description="A sweep's grid.")
    records: int | None = Field(None, ge=0, description="Records expected (compare).")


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

        document = {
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
        ProvenanceFile.model_validate(document)  # what is written is what the reader takes
        return document


def inputs_of(
    layout_refs: Iterable[str], goals_refs: Iterable[str | None]
) -> tuple[dict[str, str], dict[str, str]]:
    """SHA-256 of each layout (its grid) and goals tree (its checked contents) named."""
    from attentional.sessions.simulation import _layout, _tree

    layouts = {ref: _layout(ref).content_hash() for ref in layout_refs}
    goals = {
        ref or "shipped": hashlib.sha256(_tree(ref).model_dump_json().encode("utf-8")).hexdigest()
        for ref in goals_refs
    }
    return layouts, goals


def write_provenance(out: Path, provenance: Provenance) -> None:
    """Write ``OUT/provenance.json`` atomically."""
    write_json_atomic(out / PROVENANCE, provenance.as_json())


def checksum(value_maps: dict[str, Any]) -> str:
    """SHA-256 of a set of value maps: names, dtypes, shapes and contents, in name order.

    ``value_maps``: ``{name: Q}`` (a :class:`~attentional.learning.files.ValueMap` counts
    as its ``q``).
    """
    import numpy as np

    digest = hashlib.sha256()
    for name in sorted(value_maps):
        array = np.ascontiguousarray(getattr(value_maps[name], "q", value_maps[name]))
        digest.update(f"{name}|{array.dtype.str}|{array.shape}|".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def learned_checksums(records: Iterable[dict[str, Any]]) -> dict[str, str]:
    """Each simulation's learned value maps' checksum (as its record holds it), by ``seedS``."""
    found = {}
    for record in records:
        value = record.get("value_maps")
        if isinstance(value, str) and isinstance(record.get("seed"), int):
            found[f"seed{record['seed']}"] = value
    return found


def provenance_of(
    kind: str,
    config: Any,
    invocation: Invocation | None = None,
    value_maps: dict[str, str] | None = None,
    layout: Any = None,
    goals: str | None = None,
    extra: dict[str, Any] | None = None,
) -> Provenance:
    """The provenance of a command's folder.

    Args:
        kind: The kind of run.
        config: Its :class:`~attentional.sessions.config.ExperimentConfig`.
        invocation: The command line.
        value_maps: Checksums (:func:`checksum`) of the value maps used, by name.
        layout: The :class:`~attentional.world.layout.Layout` used (default: the config's).
        goals: The goals tree file used (default: the config's).
        extra: What else the kind of run records (``{"sweep": grid}`` for a fixed grid).
    """
    if layout is not None:
        layouts = {layout.name: layout.content_hash()}
        _, tree = inputs_of((), (goals,))
    else:
        from attentional.sessions.simulation import layout_at_seed

        run = config.experiment  # a layout per seed (generated:seed): each simulation's
        refs = {layout_at_seed(run.layout, seed) for seed in run.seeds().values()}
        layouts, tree = inputs_of(sorted(refs), (run.goals,))
    return Provenance(
        kind,
        config.model_dump(mode="json", exclude_none=True),
        invocation or Invocation(),
        layouts,
        tree,
        dict(value_maps or {}),
        dict(extra or {}),
    )


def record_provenance(folder: Any, *args: Any, **kwargs: Any) -> None:
    """One call for a command's folder: :func:`provenance_of` written through the folder.

    ``folder``: the :class:`~attentional.engine.folder.ResultsFolder` it holds (its
    manifest lists the file); the other arguments are :func:`provenance_of`'s.
    """
    with folder.writing([PROVENANCE]):
        write_provenance(folder.path, provenance_of(*args, **kwargs))


def read_provenance(out: Path) -> dict[str, Any] | None:
    """A folder's ``provenance.json`` (None if it has none).

    Raises:
        InputError: If it is there but not a provenance file.
    """
    path = out / PROVENANCE
    if not (path.exists() or path.is_symlink()):
        return None
    try:
        data = read_json(path, "provenance file", MAX_PROVENANCE_BYTES)
    except FileNotFoundError:
        raise InputError(path, "no such provenance file (a symbolic link to nothing)") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(path, "not a provenance file of this version")
    try:
        ProvenanceFile.model_validate(data)
    except ValidationError as error:
        raise validation_error(error, path) from None
    return data


def differing_settings(config: dict[str, Any]) -> list[tuple[str, Any]]:
    """``(section.key, value)`` of each setting of ``config`` that is not its default."""
    from attentional.sessions.config import ExperimentConfig

    defaults = ExperimentConfig().model_dump(mode="json", exclude_none=True)
    found = []
    for section, values in config.items():
        if not isinstance(values, dict):
            continue
        for key, value in values.items():
            if defaults.get(section, {}).get(key) != value:
                found.append((f"{section}.{key}", value))
    return found


def describe(out: Path) -> list[str]:
    """What a results folder is, as lines: kind, settings, records, status, the rerun command.

    Raises:
        InputError: If ``out`` is not a results folder.
    """
    from attentional.engine.folder import RECORDS
    from attentional.manifest import VALUE_MAPS, read_manifest

    if not out.is_dir():
        raise InputError(out, "not a folder")
    read = read_manifest(out, "it is not a results folder")
    if read is None:
        raise InputError(out, "not a results folder (no .attentional.json)")
    if read.kind == VALUE_MAPS:
        raise InputError(out, "a folder of value maps, not results: `attentional value-maps show`")
    manifest = read.model_dump(mode="json")
    provenance = read_provenance(out)
    kind = read.kind
    records = out / RECORDS
    count = len(list(records.glob("sim-*.json"))) if records.is_dir() else 0
    finished = "summary.json" in manifest["files"] and not manifest.get("pending")
    lines = [f"{out}: {kind}"]
    if provenance is None:
        lines.append("no provenance.json (written by an older version)")
    else:
        lines[0] += f" (attentional {provenance.get('version')})"
    expected = _expected_records(kind, provenance)
    recorded = f"{count} of {expected}" if expected is not None else str(count)
    status = "finished" if finished else "unfinished (run the command again to resume)"
    if kind == "simulate":  # one session, no records: its measures are its summary
        lines.append(f"status: {status}")
    else:
        lines.append(f"status: {status}; simulation records: {recorded}")
    if provenance is None:
        return lines
    grid = provenance.get("sweep")
    if isinstance(grid, dict):
        points = 1
        for values in grid.values():
            points *= len(values)
        axes = "; ".join(
            f"{json.dumps(key)} = {json.dumps(values)}" for key, values in grid.items()
        )
        lines.append(f"grid ({plural(points, 'point')}): {axes}")
    changed = differing_settings(provenance.get("config", {}))
    lines.append("settings that differ from the defaults:" if changed else "default settings")
    lines += [f"  {name} = {json.dumps(value)}" for name, value in changed]
    if provenance.get("overrides"):
        lines.append(f"--set: {' '.join(provenance['overrides'])}")
    layouts = ", ".join(f"{name} ({sha[:12]})" for name, sha in provenance["layouts"].items())
    goals = ", ".join(f"{name} ({sha[:12]})" for name, sha in provenance["goals"].items())
    lines.append(f"layouts: {layouts}; goals tree: {goals}")
    lines.append(f"value maps: {len(provenance['value_maps'])} checksummed in provenance.json")
    command = provenance.get("command") or []
    if command:
        lines.append(f"rerun: {' '.join(_shell_word(word) for word in command)}")
    return lines


def _expected_records(kind: str, provenance: dict[str, Any] | None) -> int | None:
    if provenance is None:
        return None
    config = provenance.get("config", {})
    simulations = config.get("experiment", {}).get("simulations")
    if kind == "simulate" or not isinstance(simulations, int):
        return None
    records = provenance.get("records")
    if type(records) is int:  # a grid whose points run different numbers of simulations
        return records
    grid = provenance.get("sweep")
    if isinstance(grid, dict):
        for values in grid.values():
            simulations *= len(values)
    return int(simulations)


def _shell_word(word: str) -> str:
    import shlex

    return shlex.quote(word)
